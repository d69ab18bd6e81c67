#include "effector/filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "core/parallel.h"

namespace nytr::effector {

namespace {

// The layers filtered, as floats: the four light parts and the unshadowed direct light (fx 0-4,
// diffuse ones demodulated), the beauty, then the light groups.
struct Layers {
  int count = 0;
  std::vector<float> data;  // pixel-major: n x count x 3
  float* at(size_t i) { return &data[i * size_t(count) * 3]; }
  const float* at(size_t i) const { return &data[i * size_t(count) * 3]; }
};

// fx layers divided by the albedo (kEffectLayers order: direct_diffuse, direct_specular,
// indirect_diffuse, indirect_specular, unshadowed, albedo).
constexpr bool kDemodulated[5] = {true, false, true, false, true};
constexpr float kAlbedoFloor = 1e-3f;

// The three guides, each with its own variance: the direct light (fx 0, 1, 4 and the light groups,
// which are direct light), the indirect light (fx 2, 3) and the beauty. A layer is weighted by its
// guide's luminance differences.
enum Guide : int { kDirect = 0, kIndirect = 1, kBeauty = 2, kGuides = 3 };
constexpr int kBeautyLayer = 5;
Guide guide_of_layer(int layer) {
  if (layer == 2 || layer == 3) return kIndirect;
  if (layer == kBeautyLayer) return kBeauty;
  return kDirect;
}
// The weight classes: a guide's weights, with (odd) or without (even) the albedo weight. A layer's
// class is its guide's, with the albedo weight unless it is demodulated; each guide's variance is
// carried with the weights of its own layer's class (fx 0, fx 2, the beauty).
constexpr int kClasses = 2 * kGuides;
int class_of_layer(int layer) {
  const bool demodulated = layer < 5 && kDemodulated[layer];
  return 2 * guide_of_layer(layer) + (demodulated ? 0 : 1);
}
constexpr int kGuideClass[kGuides] = {0, 2, 5};
// The guide values of pixel i: demodulated direct diffuse, demodulated indirect diffuse, beauty.
std::array<float, kGuides> guides(const float* v) {
  return {luminance(Color(v[0], v[1], v[2])), luminance(Color(v[6], v[7], v[8])),
          luminance(Color(v[15], v[16], v[17]))};
}

}  // namespace

void filter_frame(film::EffectFrame& f, const FilterOptions& o, int threads) {
  const int W = f.width, H = f.height;
  const size_t n = size_t(W) * size_t(H);
  if (n == 0 || o.iterations <= 0) return;
  const int groups = int(f.light_groups.size());
  Layers cur;
  cur.count = 5 + 1 + groups;
  const int stride = cur.count * 3;
  cur.data.resize(n * size_t(stride));
  std::vector<uint8_t> class_of(static_cast<size_t>(stride));
  for (int k = 0; k < stride; ++k) class_of[size_t(k)] = uint8_t(class_of_layer(k / 3));
  std::vector<Vec3> N(n), albedo(n);
  // Pixels the filter leaves alone (the background, no normal); the others are only mixed with
  // pixels of the same object.
  std::vector<uint8_t> surface(n);
  for (size_t i = 0; i < n; ++i) {
    const film::EffectPixel& p = f.pixels[i];
    albedo[i] = film::EffectFrame::color(p.fx[5]);
    const Vec3 nn = film::EffectFrame::color(p.N);
    const float len = glm::length(nn);
    N[i] = len > 0.f ? nn / len : Vec3(0.f);
    surface[i] = p.object_id != film::kBackgroundId && std::isfinite(p.depth) && N[i] != Vec3(0.f);
    float* v = cur.at(i);
    for (int l = 0; l < 5; ++l) {
      const Color c = film::EffectFrame::color(p.fx[l]);
      for (int k = 0; k < 3; ++k) v[l * 3 + k] = kDemodulated[l] ? c[k] / std::max(albedo[i][k], kAlbedoFloor) : c[k];
    }
    for (int k = 0; k < 3; ++k) v[15 + k] = p.rgb[k];
    for (int g = 0; g < groups; ++g) {
      const Color c = f.group(i, size_t(g));
      for (int k = 0; k < 3; ++k) v[18 + g * 3 + k] = c[k];
    }
  }
  // The geometric weight of tap q for pixel p (0: another object, a surface facing elsewhere, off
  // p's tangent plane), and the albedo weight, which only the layers filtered as they are (not
  // demodulated) get: texture in the demodulated layers is divided out, so stopping them at
  // albedo edges would only shrink their footprint on a textured surface to its texture's cells.
  auto geometric = [&](size_t p, size_t q) {
    const film::EffectPixel& pp = f.pixels[p];
    const film::EffectPixel& pq = f.pixels[q];
    if (!surface[q] || pq.object_id != pp.object_id) return 0.f;
    if (q == p) return 1.f;
    const float c = std::max(0.f, glm::dot(N[p], N[q]));
    float w = std::pow(c, o.normal_power);
    const Vec3 d(pq.P[0] - pp.P[0], pq.P[1] - pp.P[1], pq.P[2] - pp.P[2]);
    w *= std::exp(-std::abs(glm::dot(N[p], d)) / (o.plane_sigma * std::max(pp.depth, 1e-6f)));
    return w;
  };
  auto albedo_weight = [&](size_t p, size_t q) {
    const Vec3 da = albedo[p] - albedo[q];
    return std::exp(-glm::dot(da, da) / (o.albedo_sigma * o.albedo_sigma));
  };

  // Each guide's noise variance per pixel. The frame holds no per-pixel sample variance, so it is
  // estimated from second differences: along a direction d, e = l_p - (l_{p-d} + l_{p+d}) / 2 has
  // variance 1.5 σ² for independent noise, and no part of a linear gradient. Of the four directions
  // (two axes, two diagonals) whose both neighbours lie on p's surface, the smallest e² is kept, as
  // one of them runs along any shadow or band edge through p (so an edge is not taken for noise);
  // the 3x3 mean of that, divided by 1.5 times the mean of the smallest of four χ²₁ (0.1208), is
  // the variance. It is then carried through the passes.
  std::vector<std::array<float, kGuides>> g(n), var(n), var_next(n), e2(n), sigma(n);
  auto fill_guides = [&]() {
    parallel_chunks(H, 8, threads, [&](int y0, int y1) {
      for (size_t p = size_t(y0) * size_t(W); p < size_t(y1) * size_t(W); ++p) g[p] = guides(cur.at(p));
    });
  };
  fill_guides();
  // The variance estimate compares neighbours on the same surface; for the beauty guide, which is
  // not demodulated, also of the same albedo (for the demodulated guides texture is no edge).
  auto same_surface = [&](size_t p, size_t q, int guide) {
    const float w = geometric(p, q);
    return (guide == kBeauty ? w * albedo_weight(p, q) : w) > 0.5f;
  };
  parallel_chunks(H, 8, threads, [&](int y0, int y1) {
    const int dx[4] = {1, 0, 1, 1}, dy[4] = {0, 1, 1, -1};
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < W; ++x) {
        const size_t p = size_t(y) * size_t(W) + size_t(x);
        std::array<float, kGuides> best;
        best.fill(kInfinity);
        if (surface[p])
          for (int d = 0; d < 4; ++d) {
            const int ax = x - dx[d], ay = y - dy[d], bx = x + dx[d], by = y + dy[d];
            if (ax < 0 || bx < 0 || ax >= W || bx >= W || ay < 0 || by < 0 || ay >= H || by >= H) continue;
            const size_t a = size_t(ay) * size_t(W) + size_t(ax), b = size_t(by) * size_t(W) + size_t(bx);
            for (int c = 0; c < kGuides; ++c) {
              if (!same_surface(p, a, c) || !same_surface(p, b, c)) continue;
              const float e = g[p][size_t(c)] - 0.5f * (g[a][size_t(c)] + g[b][size_t(c)]);
              best[size_t(c)] = std::min(best[size_t(c)], e * e);
            }
          }
        // No estimate (no direction on the surface): left out of the neighbours' mean.
        for (float& e : best)
          if (e == kInfinity) e = -1.f;
        e2[p] = best;
      }
  });
  parallel_chunks(H, 8, threads, [&](int y0, int y1) {
    constexpr double kScale = 1.0 / (1.5 * 0.1208);
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < W; ++x) {
        const size_t p = size_t(y) * size_t(W) + size_t(x);
        std::array<double, kGuides> m{};
        std::array<int, kGuides> count{};
        if (surface[p])
          for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
              const int qx = x + i, qy = y + j;
              if (qx < 0 || qy < 0 || qx >= W || qy >= H) continue;
              const size_t q = size_t(qy) * size_t(W) + size_t(qx);
              for (int c = 0; c < kGuides; ++c) {
                if (e2[q][size_t(c)] < 0.f || !same_surface(p, q, c)) continue;
                m[size_t(c)] += e2[q][size_t(c)];
                ++count[size_t(c)];
              }
            }
        for (int c = 0; c < kGuides; ++c)
          var[p][size_t(c)] = count[size_t(c)] ? float(m[size_t(c)] / count[size_t(c)] * kScale) : 0.f;
      }
  });

  const float h3[3] = {1.f / 4, 1.f / 2, 1.f / 4};
  // The first pass compares the guides blurred over 3x3 on the surface, not the raw ones. The raw
  // noise of path-traced light is skewed (rare bright paths): light weights that compare a pixel's
  // own noise down-weight a bright sample at every neighbour, but not at its own pixel, which is
  // averaged down with the others, so the filtered light loses energy (32 spp soda can: the ground's
  // indirect light 10 % low, 1 % with the blur and the symmetric scale below). Later passes compare
  // the iterate, already smooth.
  auto prefilter_guides = [&]() {
    std::vector<std::array<float, kGuides>> blurred(n);
    parallel_chunks(H, 8, threads, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < W; ++x) {
          const size_t p = size_t(y) * size_t(W) + size_t(x);
          if (!surface[p]) {
            blurred[p] = g[p];
            continue;
          }
          std::array<double, kGuides> a{}, ws{};
          for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
              const int qx = x + i, qy = y + j;
              if (qx < 0 || qy < 0 || qx >= W || qy >= H) continue;
              const size_t q = size_t(qy) * size_t(W) + size_t(qx);
              const float wg = h3[i + 1] * h3[j + 1] * geometric(p, q);
              if (!(wg > 0.f)) continue;
              for (int c = 0; c < kGuides; ++c) {
                const float w = c == kBeauty ? wg * albedo_weight(p, q) : wg;
                a[size_t(c)] += w * g[q][size_t(c)];
                ws[size_t(c)] += w;
              }
            }
          // The centre tap has weight 1/4 in every class, so every ws > 0.
          for (int c = 0; c < kGuides; ++c) blurred[p][size_t(c)] = float(a[size_t(c)] / ws[size_t(c)]);
        }
    });
    g.swap(blurred);
  };

  Layers next = cur;
  const float h[5] = {1.f / 16, 1.f / 4, 3.f / 8, 1.f / 4, 1.f / 16};
  for (int it = 0; it < o.iterations; ++it) {
    const int step = 1 << it;
    if (it == 0)
      prefilter_guides();
    else
      fill_guides();
    // The light weight's scale: each guide's standard deviation, its variance blurred over the 3x3
    // neighbours on the surface (as SVGF, Schied et al. 2017).
    parallel_chunks(H, 8, threads, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < W; ++x) {
          const size_t p = size_t(y) * size_t(W) + size_t(x);
          std::array<double, kGuides> vs{};
          double ws = 0;
          if (surface[p])
            for (int j = -1; j <= 1; ++j)
              for (int i = -1; i <= 1; ++i) {
                const int qx = x + i, qy = y + j;
                if (qx < 0 || qy < 0 || qx >= W || qy >= H) continue;
                const size_t q = size_t(qy) * size_t(W) + size_t(qx);
                if (!surface[q] || f.pixels[q].object_id != f.pixels[p].object_id) continue;
                const float w = h3[i + 1] * h3[j + 1];
                for (int c = 0; c < kGuides; ++c) vs[size_t(c)] += w * var[q][size_t(c)];
                ws += w;
              }
          for (int c = 0; c < kGuides; ++c) sigma[p][size_t(c)] = ws > 0 ? float(std::sqrt(vs[size_t(c)] / ws)) : 0.f;
        }
    });
    parallel_chunks(H, 8, threads, [&](int y0, int y1) {
      std::vector<double> acc(static_cast<size_t>(stride));
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < W; ++x) {
          const size_t p = size_t(y) * size_t(W) + size_t(x);
          float* out = next.at(p);
          const float* in = cur.at(p);
          if (!surface[p]) {
            std::copy(in, in + stride, out);
            var_next[p] = var[p];
            continue;
          }
          std::fill(acc.begin(), acc.end(), 0.0);
          std::array<double, kClasses> wsum{};
          std::array<double, kGuides> vsum{};
          for (int j = -2; j <= 2; ++j) {
            const int qy = y + j * step;
            if (qy < 0 || qy >= H) continue;
            for (int i = -2; i <= 2; ++i) {
              const int qx = x + i * step;
              if (qx < 0 || qx >= W) continue;
              const size_t q = size_t(qy) * size_t(W) + size_t(qx);
              const float wg = h[i + 2] * h[j + 2] * geometric(p, q);
              if (!(wg > 0.f)) continue;
              const float wa = albedo_weight(p, q);
              std::array<float, kClasses> w;
              for (size_t c = 0; c < kGuides; ++c) {
                // The same scale for p and q (the larger of theirs), so that w_pq = w_qp: a bright
                // outlier is not averaged down at its own pixel more than its neighbours take of it.
                const float scale = o.light_sigma * std::max(sigma[p][c], sigma[q][c]) +
                                    o.light_floor * std::max({g[p][c], g[q][c], 1e-4f});
                w[2 * c] = wg * std::exp(-std::abs(g[p][c] - g[q][c]) / scale);
                w[2 * c + 1] = w[2 * c] * wa;
              }
              const float* v = cur.at(q);
              for (int k = 0; k < stride; ++k) acc[size_t(k)] += double(w[class_of[size_t(k)]]) * double(v[k]);
              for (int c = 0; c < kClasses; ++c) wsum[size_t(c)] += w[size_t(c)];
              for (int c = 0; c < kGuides; ++c) {
                const double wc = w[size_t(kGuideClass[c])];
                vsum[size_t(c)] += wc * wc * var[q][size_t(c)];
              }
            }
          }
          // The centre tap always counts (its weights are 1), so every wsum > 0.
          for (int k = 0; k < stride; ++k) out[k] = float(acc[size_t(k)] / wsum[class_of[size_t(k)]]);
          for (int c = 0; c < kGuides; ++c) {
            const double ws = wsum[size_t(kGuideClass[c])];
            var_next[p][size_t(c)] = float(vsum[size_t(c)] / (ws * ws));
          }
        }
    });
    std::swap(cur, next);
    std::swap(var, var_next);
  }
  for (size_t i = 0; i < n; ++i) {
    film::EffectPixel& p = f.pixels[i];
    const float* v = cur.at(i);
    for (int l = 0; l < 5; ++l)
      for (int k = 0; k < 3; ++k) {
        const float c = kDemodulated[l] ? v[l * 3 + k] * std::max(albedo[i][k], kAlbedoFloor) : v[l * 3 + k];
        p.fx[l][k] = film::float_to_half(c);
      }
    for (int k = 0; k < 3; ++k) p.rgb[k] = v[15 + k];
    for (int g = 0; g < groups; ++g)
      for (int k = 0; k < 3; ++k)
        f.groups[(i * size_t(groups) + size_t(g)) * 3 + size_t(k)] = film::float_to_half(v[18 + g * 3 + k]);
  }
}

}  // namespace nytr::effector

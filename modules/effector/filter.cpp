#include "effector/filter.h"

#include <algorithm>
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
  size_t n = 0;
  std::vector<float> data;  // pixel-major: n x count x 3
  float* at(size_t i) { return &data[i * size_t(count) * 3]; }
  const float* at(size_t i) const { return &data[i * size_t(count) * 3]; }
};

// fx layers divided by the albedo (kEffectLayers order: direct_diffuse, direct_specular,
// indirect_diffuse, indirect_specular, unshadowed, albedo).
constexpr bool kDemodulated[5] = {true, false, true, false, true};
constexpr float kAlbedoFloor = 1e-3f;

}  // namespace

void filter_frame(film::EffectFrame& f, const FilterOptions& o, int threads) {
  const int W = f.width, H = f.height;
  const size_t n = size_t(W) * size_t(H);
  if (n == 0 || o.iterations <= 0) return;
  const int groups = int(f.light_groups.size());
  Layers cur;
  cur.count = 5 + 1 + groups;
  cur.n = n;
  cur.data.resize(n * size_t(cur.count) * 3);
  std::vector<Vec3> N(n), albedo(n);
  for (size_t i = 0; i < n; ++i) {
    const film::EffectPixel& p = f.pixels[i];
    albedo[i] = film::EffectFrame::color(p.fx[5]);
    const Vec3 nn = film::EffectFrame::color(p.N);
    const float len = glm::length(nn);
    N[i] = len > 0.f ? nn / len : Vec3(0.f);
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
  Layers next = cur;
  const float h[5] = {1.f / 16, 1.f / 4, 3.f / 8, 1.f / 4, 1.f / 16};
  const int stride = cur.count * 3;
  // The luminance the light weight compares: the beauty of the current iterate.
  auto light_of = [&](const Layers& L, size_t i) {
    const float* v = L.at(i);
    return luminance(Color(v[15], v[16], v[17]));
  };
  for (int it = 0; it < o.iterations; ++it) {
    const int step = 1 << it;
    const float light_sigma = o.light_sigma / float(step);
    parallel_chunks(H, 8, threads, [&](int y0, int y1) {
      std::vector<double> acc(static_cast<size_t>(stride));
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < W; ++x) {
          const size_t p = size_t(y) * size_t(W) + size_t(x);
          const film::EffectPixel& pp = f.pixels[p];
          float* out = next.at(p);
          const float* in = cur.at(p);
          if (pp.object_id == film::kBackgroundId || !std::isfinite(pp.depth) || N[p] == Vec3(0.f)) {
            std::copy(in, in + stride, out);
            continue;
          }
          const Vec3 Pp(pp.P[0], pp.P[1], pp.P[2]);
          const float Yp = light_of(cur, p);
          std::fill(acc.begin(), acc.end(), 0.0);
          double wsum = 0;
          for (int j = -2; j <= 2; ++j) {
            const int qy = y + j * step;
            if (qy < 0 || qy >= H) continue;
            for (int i = -2; i <= 2; ++i) {
              const int qx = x + i * step;
              if (qx < 0 || qx >= W) continue;
              const size_t q = size_t(qy) * size_t(W) + size_t(qx);
              const film::EffectPixel& pq = f.pixels[q];
              if (pq.object_id != pp.object_id) continue;
              float w = h[i + 2] * h[j + 2];
              if (q != p) {
                const float c = std::max(0.f, glm::dot(N[p], N[q]));
                w *= std::pow(c, o.normal_power);
                const Vec3 Pq(pq.P[0], pq.P[1], pq.P[2]);
                const float plane = std::abs(glm::dot(N[p], Pq - Pp)) / (o.plane_sigma * std::max(pp.depth, 1e-6f));
                w *= std::exp(-plane);
                const Vec3 da = albedo[p] - albedo[q];
                w *= std::exp(-glm::dot(da, da) / (o.albedo_sigma * o.albedo_sigma));
                const float Yq = light_of(cur, q);
                const float dl = (Yp - Yq) / (light_sigma * (Yp + Yq) + 1e-6f);
                w *= std::exp(-dl * dl);
              }
              if (!(w > 0.f)) continue;
              const float* v = cur.at(q);
              for (int k = 0; k < stride; ++k) acc[size_t(k)] += double(w) * double(v[k]);
              wsum += w;
            }
          }
          // The centre tap always counts (its weight is the kernel's), so wsum > 0.
          for (int k = 0; k < stride; ++k) out[k] = float(acc[size_t(k)] / wsum);
        }
    });
    std::swap(cur, next);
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

#include "effector/outline.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <span>
#include <tuple>
#include <vector>

#include "core/parallel.h"

namespace nytr::effector {

void GBuffer::resize(int w, int h) {
  width = w;
  height = h;
  size_t n = size_t(w) * size_t(h);
  depth.assign(n, kInfinity);
  N.assign(n, Vec3(0.f));
  object_id.assign(n, 0xFFFFFFFFu);
  material_id.assign(n, 0xFFFFFFFFu);
}

namespace {

// is_edge_pair with the normal threshold's cosine given (it is the same for every pair).
bool edge_between(const GBuffer& g, size_t a, size_t b, const OutlineParams& p, float cos_limit) {
  if (p.ids && g.object_id[a] != g.object_id[b]) return true;
  bool hit_a = std::isfinite(g.depth[a]), hit_b = std::isfinite(g.depth[b]);
  if (p.depth > 0.f) {
    if (hit_a != hit_b) return true;
    if (hit_a && std::abs(g.depth[a] - g.depth[b]) > p.depth * std::min(g.depth[a], g.depth[b])) return true;
  }
  if (p.normal_degrees < 180.f && hit_a && hit_b) {
    float la = glm::length(g.N[a]), lb = glm::length(g.N[b]);
    if (la > 0.f && lb > 0.f) {
      float c = glm::dot(g.N[a], g.N[b]) / (la * lb);
      if (c < cos_limit) return true;
    }
  }
  return false;
}

}  // namespace

bool is_edge_pair(const GBuffer& g, size_t a, size_t b, const OutlineParams& p) {
  return edge_between(g, a, b, p, std::cos(glm::radians(p.normal_degrees)));
}

namespace {

bool is_edge_pixel(const GBuffer& g, int x, int y, const OutlineParams& p, float cos_limit) {
  size_t a = g.index(x, y);
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    int nx = x + dx[k], ny = y + dy[k];
    if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
    if (edge_between(g, a, g.index(nx, ny), p, cos_limit)) return true;
  }
  return false;
}

}  // namespace

namespace {

// The edge masks of a set of outlines, and the coverage a pixel gets under one of them.
class EdgeMasks {
 public:
  EdgeMasks(const GBuffer& g, const std::vector<const OutlineParams*>& outline_of_material, int threads) : g_(g) {
    // One edge mask per outline (materials may share thresholds, but each has its own node), made
    // before the coverage pass; outlines of the same thresholds (ids, depth, normal angle) share one.
    // With each mask, per row the count of edge pixels left of each x (W + 1 entries a row), so the
    // search below skips in one step the rows of its square that hold none (most of them).
    using Thresholds = std::tuple<bool, float, float>;
    auto thresholds = [](const OutlineParams& p) { return Thresholds(p.ids, p.depth, p.normal_degrees); };
    std::map<Thresholds, Mask> masks;
    const size_t W1 = size_t(g.width) + 1;
    for (const OutlineParams* p : outline_of_material) {
      if (!p || edges_.count(p)) continue;
      auto [it, fresh] = masks_.try_emplace(thresholds(*p));
      edges_[p] = &it->second;
      if (!fresh) continue;
      Mask& m = it->second;
      m.edge.resize(size_t(g.width) * size_t(g.height));
      m.before.resize(W1 * size_t(g.height));
      const float cos_limit = std::cos(glm::radians(p->normal_degrees));
      parallel_chunks(g.height, 16, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
          uint32_t* before = &m.before[size_t(y) * W1];
          before[0] = 0;
          for (int x = 0; x < g.width; ++x) {
            const uint8_t e = is_edge_pixel(g, x, y, *p, cos_limit);
            m.edge[g.index(x, y)] = e;
            before[x + 1] = before[x] + e;
          }
        }
      });
    }
  }

  // clamp01(width - D), D the distance from (x, y) to the nearest edge pixel of outline p.
  float coverage(int x, int y, const OutlineParams& p) const {
    const Mask& mask = *edges_.at(&p);
    const std::vector<uint8_t>& e = mask.edge;
    const size_t W1 = size_t(g_.width) + 1;
    // Search the square that can hold an edge pixel nearer than `width`.
    const int r = int(std::ceil(p.width));
    const int x0 = std::max(0, x - r), x1 = std::min(g_.width - 1, x + r);
    float best = kInfinity;
    for (int oy = -r; oy <= r; ++oy) {
      const int sy = y + oy;
      if (sy < 0 || sy >= g_.height) continue;
      const uint32_t* before = &mask.before[size_t(sy) * W1];
      if (before[x1 + 1] == before[x0]) continue;  // no edge pixel in this row of the square
      for (int sx = x0; sx <= x1; ++sx) {
        if (!e[g_.index(sx, sy)]) continue;
        const int ox = sx - x;
        best = std::min(best, std::sqrt(float(ox * ox + oy * oy)));
      }
    }
    return std::clamp(p.width - best, 0.f, 1.f);
  }

 private:
  struct Mask {
    std::vector<uint8_t> edge;
    std::vector<uint32_t> before;
  };
  const GBuffer& g_;
  std::map<std::tuple<bool, float, float>, Mask> masks_;
  std::map<const OutlineParams*, const Mask*> edges_;
};

const OutlineParams* outline_of(const std::vector<const OutlineParams*>& outline_of_material, uint32_t m) {
  return m < outline_of_material.size() ? outline_of_material[m] : nullptr;
}

}  // namespace

BigVector<float> outline_coverage(const GBuffer& g, const std::vector<const OutlineParams*>& outline_of_material,
                                  int threads) {
  BigVector<float> cov(size_t(g.width) * size_t(g.height), 0.f);
  const EdgeMasks masks(g, outline_of_material, threads);
  parallel_chunks(g.height, 16, threads, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < g.width; ++x)
        if (const OutlineParams* p = outline_of(outline_of_material, g.material_id[g.index(x, y)]))
          cov[g.index(x, y)] = masks.coverage(x, y, *p);
  });
  return cov;
}

float majority_share(const GBuffer& g, std::span<const float> alpha, size_t p, size_t q, size_t a, size_t b) {
  constexpr uint32_t kNone = 0xFFFFFFFFu;
  if (g.object_id[q] == kNone) return std::clamp(alpha[p], 0.5f, 1.f);
  if (g.object_id[p] == kNone) return std::clamp(1.f - alpha[p], 0.5f, 1.f);
  // Both sides are surfaces: the pixel's depth and normal are means over its samples, so
  // (d_p, N_p) = c (d_a, N_a) + (1 - c) (d_b, N_b) with a and b the two surfaces' own values; c by
  // least squares, the depths relative to the nearer surface's.
  if (!std::isfinite(g.depth[a]) || !std::isfinite(g.depth[b]) || !std::isfinite(g.depth[p])) return 1.f;
  const float la = glm::length(g.N[a]), lb = glm::length(g.N[b]);
  if (!(la > 0.f) || !(lb > 0.f)) return 1.f;
  const float s = std::max(std::min(g.depth[a], g.depth[b]), 1e-6f);
  const Vec3 Na = g.N[a] / la, Nb = g.N[b] / lb;
  const float yd = (g.depth[a] - g.depth[b]) / s, xd = (g.depth[p] - g.depth[b]) / s;
  const Vec3 yn = Na - Nb, xn = g.N[p] - Nb;
  const float yy = yd * yd + glm::dot(yn, yn);
  // Two surfaces this alike (depths within 10 %, normals within 6 degrees) cannot be told apart.
  if (!(yy > 0.01f)) return 1.f;
  return std::clamp((xd * yd + glm::dot(xn, yn)) / yy, 0.5f, 1.f);
}

OutlineInk outline_ink(const GBuffer& g, std::span<const float> alpha,
                       const std::vector<const OutlineParams*>& outline_of_material, int threads) {
  const size_t n = size_t(g.width) * size_t(g.height);
  OutlineInk ink;
  ink.weight.assign(n, 0.f);
  ink.color.assign(n, Color(0.f));
  const EdgeMasks masks(g, outline_of_material, threads);
  parallel_chunks(g.height, 16, threads, [&](int y0, int y1) {
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < g.width; ++x) {
        const size_t p = g.index(x, y);
        const OutlineParams* own = outline_of(outline_of_material, g.material_id[p]);
        const float cov = own ? masks.coverage(x, y, *own) : 0.f;
        float weight = cov;
        Color color = own ? own->color * cov : Color(0.f);
        // The first 4-neighbour of another object: p is a silhouette pixel, shared with that object.
        for (int k = 0; k < 4; ++k) {
          const int qx = x + dx[k], qy = y + dy[k];
          if (qx < 0 || qy < 0 || qx >= g.width || qy >= g.height) continue;
          const size_t q = g.index(qx, qy);
          if (g.object_id[q] == g.object_id[p]) continue;
          // Each surface's own values one pixel further from the edge, where it has one.
          const int ax = x - dx[k], ay = y - dy[k], bx = qx + dx[k], by = qy + dy[k];
          const bool a_in =
              ax >= 0 && ay >= 0 && ax < g.width && ay < g.height && g.object_id[g.index(ax, ay)] == g.object_id[p];
          const bool b_in =
              bx >= 0 && by >= 0 && bx < g.width && by < g.height && g.object_id[g.index(bx, by)] == g.object_id[q];
          const float c = majority_share(g, alpha, p, q, a_in ? g.index(ax, ay) : p, b_in ? g.index(bx, by) : q);
          const OutlineParams* other = outline_of(outline_of_material, g.material_id[q]);
          const float cov_other = other ? masks.coverage(x, y, *other) : 0.f;
          weight = c * cov + (1.f - c) * cov_other;
          color = (own ? own->color * (c * cov) : Color(0.f)) +
                  (other ? other->color * ((1.f - c) * cov_other) : Color(0.f));
          break;
        }
        ink.weight[p] = weight;
        ink.color[p] = color;
      }
  });
  return ink;
}

}  // namespace nytr::effector

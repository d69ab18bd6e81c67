#include "effector/outline.h"

#include <algorithm>
#include <cmath>
#include <map>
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

BigVector<float> outline_coverage(const GBuffer& g, const std::vector<const OutlineParams*>& outline_of_material,
                                  int threads) {
  BigVector<float> cov(size_t(g.width) * size_t(g.height), 0.f);
  // One edge mask per outline (materials may share thresholds, but each has its own node), made
  // before the coverage pass.
  // With each mask, per row the count of edge pixels left of each x (W + 1 entries a row), so the
  // search below skips in one step the rows of its square that hold none (most of them).
  struct Mask {
    std::vector<uint8_t> edge;
    std::vector<uint32_t> before;
  };
  // Outlines of the same thresholds (ids, depth, normal angle) share one mask.
  using Thresholds = std::tuple<bool, float, float>;
  auto thresholds = [](const OutlineParams& p) { return Thresholds(p.ids, p.depth, p.normal_degrees); };
  std::map<Thresholds, Mask> masks;
  std::map<const OutlineParams*, const Mask*> edges;
  const size_t W1 = size_t(g.width) + 1;
  for (const OutlineParams* p : outline_of_material) {
    if (!p || edges.count(p)) continue;
    auto [it, fresh] = masks.try_emplace(thresholds(*p));
    edges[p] = &it->second;
    if (!fresh) continue;
    Mask& m = it->second;
    m.edge.resize(cov.size());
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
  parallel_chunks(g.height, 16, threads, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < g.width; ++x) {
        uint32_t m = g.material_id[g.index(x, y)];
        if (m >= outline_of_material.size() || !outline_of_material[m]) continue;
        const OutlineParams& p = *outline_of_material[m];
        const Mask& mask = *edges.at(&p);
        const std::vector<uint8_t>& e = mask.edge;
        // Search the square that can hold an edge pixel nearer than `width`.
        int r = int(std::ceil(p.width));
        const int x0 = std::max(0, x - r), x1 = std::min(g.width - 1, x + r);
        float best = kInfinity;
        for (int oy = -r; oy <= r; ++oy) {
          const int sy = y + oy;
          if (sy < 0 || sy >= g.height) continue;
          const uint32_t* before = &mask.before[size_t(sy) * W1];
          if (before[x1 + 1] == before[x0]) continue;  // no edge pixel in this row of the square
          for (int sx = x0; sx <= x1; ++sx) {
            if (!e[g.index(sx, sy)]) continue;
            const int ox = sx - x;
            best = std::min(best, std::sqrt(float(ox * ox + oy * oy)));
          }
        }
        cov[g.index(x, y)] = std::clamp(p.width - best, 0.f, 1.f);
      }
    }
  });
  return cov;
}

}  // namespace nytr::effector

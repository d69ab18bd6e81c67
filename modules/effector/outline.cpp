#include "effector/outline.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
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

// `silhouette`, where given, marks the pixels shared with another object: their depth and normal are
// means over both objects, so their depth and normal steps to their own object's pixels are not
// edges (the silhouette is, through the ids).
bool is_edge_pixel(const GBuffer& g, int x, int y, const OutlineParams& p, float cos_limit,
                   const std::vector<uint8_t>* silhouette = nullptr) {
  size_t a = g.index(x, y);
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    int nx = x + dx[k], ny = y + dy[k];
    if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
    const size_t b = g.index(nx, ny);
    if (silhouette && g.object_id[a] == g.object_id[b] && ((*silhouette)[a] || (*silhouette)[b])) continue;
    if (edge_between(g, a, b, p, cos_limit)) return true;
  }
  return false;
}

}  // namespace

namespace {

// A silhouette pixel (x, y): its first 4-neighbour q of another object, and the pixels one further
// from the edge on each side (a of p's object, b of q's; p or q where there is none).
struct Shared {
  size_t q, a, b;
};
std::optional<Shared> shared_with(const GBuffer& g, int x, int y) {
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  const size_t p = g.index(x, y), W = size_t(g.width);
  const uint32_t id = g.object_id[p];
  // Inside an object (most pixels): no neighbour of another one.
  if (x > 0 && y > 0 && x + 1 < g.width && y + 1 < g.height && g.object_id[p - 1] == id && g.object_id[p + 1] == id &&
      g.object_id[p - W] == id && g.object_id[p + W] == id)
    return std::nullopt;
  for (int k = 0; k < 4; ++k) {
    const int qx = x + dx[k], qy = y + dy[k];
    if (qx < 0 || qy < 0 || qx >= g.width || qy >= g.height) continue;
    const size_t q = g.index(qx, qy);
    if (g.object_id[q] == g.object_id[p]) continue;
    const int ax = x - dx[k], ay = y - dy[k], bx = qx + dx[k], by = qy + dy[k];
    const bool a_in =
        ax >= 0 && ay >= 0 && ax < g.width && ay < g.height && g.object_id[g.index(ax, ay)] == g.object_id[p];
    const bool b_in =
        bx >= 0 && by >= 0 && bx < g.width && by < g.height && g.object_id[g.index(bx, by)] == g.object_id[q];
    return Shared{q, a_in ? g.index(ax, ay) : p, b_in ? g.index(bx, by) : q};
  }
  return std::nullopt;
}

// The edge masks of a set of outlines, and the coverage a pixel gets under one of them. With
// `alpha`, the distances to silhouette edge pixels are corrected by where the silhouette lies in
// them: an edge pixel e shared with q's object is at distance D = |r - e| + c_e + s_q - 1 from
// pixel r, c_e its majority's share of e and s_q that object's share of q (so D = |r - e| when
// the silhouette runs along e's border, and D moves with the coverage instead of jumping a pixel
// when e's majority flips).
class EdgeMasks {
 public:
  EdgeMasks(const GBuffer& g, const std::vector<const OutlineParams*>& outline_of_material, int threads,
            std::span<const float> alpha = {})
      : g_(g) {
    if (!alpha.empty()) {
      offset_.resize(size_t(g.width) * size_t(g.height));  // read only where silhouette_ is set
      silhouette_.assign(size_t(g.width) * size_t(g.height), 0);
      parallel_chunks(g.height, 16, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
          for (int x = 0; x < g.width; ++x) {
            const std::optional<Shared> s = shared_with(g, x, y);
            if (!s) continue;
            silhouette_[g.index(x, y)] = 1;
            const size_t e = g.index(x, y);
            const float c = majority_share(g, alpha, e, s->q, s->a, s->b);
            // q's share of its own majority, seen from q towards e.
            const int qx = int(s->q % size_t(g.width)), qy = int(s->q / size_t(g.width));
            const std::optional<Shared> t = shared_with(g, qx, qy);
            const float cq = t ? majority_share(g, alpha, s->q, t->q, t->a, t->b) : 1.f;
            offset_[e] = c + (1.f - cq) - 1.f;
          }
      });
    }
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
            const uint8_t e = is_edge_pixel(g, x, y, *p, cos_limit, alpha.empty() ? nullptr : &silhouette_);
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
    // Search the square that can hold an edge pixel nearer than `width` (half a pixel more with
    // the silhouette offsets).
    const int r = int(std::ceil(p.width + (silhouette_.empty() ? 0.f : 0.5f)));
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
        const float d = std::sqrt(float(ox * ox + oy * oy));
        const size_t i = g_.index(sx, sy);
        best = std::min(best, silhouette_.empty() || !silhouette_[i] ? d : std::max(0.f, d + offset_[i]));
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
  std::vector<float> offset_;        // per pixel, with alpha
  std::vector<uint8_t> silhouette_;  // per pixel, with alpha: shared with another object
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
  const EdgeMasks masks(g, outline_of_material, threads, alpha);
  parallel_chunks(g.height, 16, threads, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < g.width; ++x) {
        const size_t p = g.index(x, y);
        const OutlineParams* own = outline_of(outline_of_material, g.material_id[p]);
        const float cov = own ? masks.coverage(x, y, *own) : 0.f;
        float weight = cov;
        Color color = own ? own->color * cov : Color(0.f);
        // A silhouette pixel, shared with the other object.
        if (const std::optional<Shared> sh = shared_with(g, x, y)) {
          const float c = majority_share(g, alpha, p, sh->q, sh->a, sh->b);
          const OutlineParams* other = outline_of(outline_of_material, g.material_id[sh->q]);
          const float cov_other = other ? masks.coverage(x, y, *other) : 0.f;
          weight = c * cov + (1.f - c) * cov_other;
          color = (own ? own->color * (c * cov) : Color(0.f)) +
                  (other ? other->color * ((1.f - c) * cov_other) : Color(0.f));
        }
        ink.weight[p] = weight;
        ink.color[p] = color;
      }
  });
  return ink;
}

}  // namespace nytr::effector

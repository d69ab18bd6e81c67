#include "intersect/heightmap.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/check.h"
#include "heightmap/nyh.h"

namespace nytr::intersect {

HeightField HeightField::from_file(const heightmap::HeightmapFile& f, bool smooth_normals) {
  HeightField hf;
  hf.width = f.width();
  hf.height = f.height();
  hf.heights = f.heights();
  hf.nodata = f.nodata_mask();
  hf.pyramid = f.pyramid();
  hf.tile_level = f.tile_level();
  hf.spacing_x = float(f.georeference().spacing_x_m);
  hf.spacing_y = float(f.georeference().spacing_y_m);
  hf.z_scale = float(f.georeference().exaggeration);
  hf.smooth_normals = smooth_normals;
  return hf;
}

namespace {

using heightmap::is_nodata;

// Everything the callbacks need, built once per heightfield.
struct Geometry {
  HeightField hf;
  std::vector<heightmap::PyramidLevel> levels;  // index k-1 = level k
  uint32_t tile_level = 1;                      // clamped to the pyramid's depth
  std::vector<uint32_t> tiles;                  // non-empty tile nodes (j * nx + i at the tile level)
  std::vector<uint8_t> tile_holes;              // per tile node: 1 if one of its samples is no-data
  // The min-max nodes of levels 1 .. tile_level-1 below each tile, copied next to each other per
  // tile (primitive) and quantised to 8 bits of the tile's height range, rounded outwards: the
  // file's levels lie row after row across the whole grid, so a walk inside one tile touched a
  // cache line (and at 16385² a page) per node row; this block is a few lines.
  uint32_t sub_nodes = 0;                 // nodes per tile below the tile level
  uint32_t sub_offset[16] = {};           // index k: first node of level k in a tile's block
  std::vector<uint8_t> sub;               // per primitive: sub_nodes (lo, hi) byte pairs
  std::vector<float> sub_base, sub_step;  // per primitive: height = base + q * step
  float pad_xy = 0, pad_z = 0;            // conservative padding of the culling boxes

  float z(uint32_t x, uint32_t y) const { return hf.heights[uint64_t(y) * hf.width + x] * hf.z_scale; }
  bool valid(uint32_t x, uint32_t y) const { return !is_nodata(hf.nodata, uint64_t(y) * hf.width + x); }
  // Range of level-k node (i, j), k >= 1, after exaggeration; false when it has no valid sample.
  bool node_range(uint32_t k, uint32_t i, uint32_t j, float& lo, float& hi) const {
    const heightmap::PyramidLevel& L = levels[k - 1];
    const float* p = hf.pyramid + 2 * (L.offset + uint64_t(j) * L.nx + i);
    if (p[0] > p[1]) return false;
    lo = p[0] * hf.z_scale;
    hi = p[1] * hf.z_scale;
    return true;
  }
};

// Height of quantisation level q (the one expression used both to build and to read the codes).
inline float dequantise(float base, float step, uint32_t q) { return base + float(q) * step; }

// Range of level-k node (i, j), 1 <= k < tile level, of the tile of primitive `prim` whose tile
// node is (ti, tj), from the compact block; false when the node has no valid sample.
inline bool sub_range(const Geometry& g, uint32_t prim, uint32_t ti, uint32_t tj, uint32_t k, uint32_t i, uint32_t j,
                      float& lo, float& hi) {
  const uint32_t side = 1u << (g.tile_level - k);
  const uint8_t* q =
      g.sub.data() + 2 * (size_t(prim) * g.sub_nodes + g.sub_offset[k] + (j - tj * side) * side + (i - ti * side));
  if (q[0] > q[1]) return false;
  lo = dequantise(g.sub_base[prim], g.sub_step[prim], q[0]);
  hi = dequantise(g.sub_base[prim], g.sub_step[prim], q[1]);
  return true;
}

// Per-ray constants of the watertight test and the slab tests.
struct RayPre {
  float o[3], d[3], inv[3];
  int kx, ky, kz;
  float Sx, Sy, Sz;
  explicit RayPre(const float org[3], const float dir[3]) {
    for (int a = 0; a < 3; ++a) {
      o[a] = org[a];
      d[a] = dir[a];
      inv[a] = 1.f / dir[a];  // +-inf for axis-parallel rays: the boxes are padded, so no 0 * inf
    }
    kz = std::fabs(d[0]) > std::fabs(d[1]) ? (std::fabs(d[0]) > std::fabs(d[2]) ? 0 : 2)
                                           : (std::fabs(d[1]) > std::fabs(d[2]) ? 1 : 2);
    kx = (kz + 1) % 3;
    ky = (kx + 1) % 3;
    if (d[kz] < 0) std::swap(kx, ky);
    Sx = d[kx] / d[kz];
    Sy = d[ky] / d[kz];
    Sz = 1.f / d[kz];
  }
  // Ray-box slab test; returns the entry distance or +inf on a miss of [tnear, tfar].
  float box(const float lo[3], const float hi[3], float tnear, float tfar) const {
    float t0 = tnear, t1 = tfar;
    for (int a = 0; a < 3; ++a) {
      float ta = (lo[a] - o[a]) * inv[a], tb = (hi[a] - o[a]) * inv[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = ta > t0 ? ta : t0;  // NaN-safe: a NaN slab does not cull
      t1 = tb < t1 ? tb : t1;
    }
    return t0 <= t1 ? t0 : kInfinity;
  }
};

// Woop, Benthin, Wald 2013, "Watertight ray/triangle intersection", with the double-precision
// fallback for edge hits. Two-sided. On a hit in (tnear, tfar) sets t, u (weight of b), v (of c).
bool triangle(const RayPre& r, const Vec3& a, const Vec3& b, const Vec3& c, float tnear, float tfar, float& t, float& u,
              float& v) {
  const float A[3] = {a.x - r.o[0], a.y - r.o[1], a.z - r.o[2]};
  const float B[3] = {b.x - r.o[0], b.y - r.o[1], b.z - r.o[2]};
  const float C[3] = {c.x - r.o[0], c.y - r.o[1], c.z - r.o[2]};
  const float Ax = A[r.kx] - r.Sx * A[r.kz], Ay = A[r.ky] - r.Sy * A[r.kz];
  const float Bx = B[r.kx] - r.Sx * B[r.kz], By = B[r.ky] - r.Sy * B[r.kz];
  const float Cx = C[r.kx] - r.Sx * C[r.kz], Cy = C[r.ky] - r.Sy * C[r.kz];
  float U = Cx * By - Cy * Bx, V = Ax * Cy - Ay * Cx, W = Bx * Ay - By * Ax;
  if (U == 0.f || V == 0.f || W == 0.f) {
    U = float(double(Cx) * By - double(Cy) * Bx);
    V = float(double(Ax) * Cy - double(Ay) * Cx);
    W = float(double(Bx) * Ay - double(By) * Ax);
  }
  if ((U < 0.f || V < 0.f || W < 0.f) && (U > 0.f || V > 0.f || W > 0.f)) return false;
  const float det = U + V + W;
  if (det == 0.f) return false;
  const float T = U * r.Sz * A[r.kz] + V * r.Sz * B[r.kz] + W * r.Sz * C[r.kz];
  const float tt = T / det;
  if (!(tt > tnear && tt < tfar)) return false;
  t = tt;
  u = V / det;
  v = W / det;
  return true;
}

struct CellHit {
  float t, u, v;
  uint32_t primitive;
  Vec3 Ng;
};

// Both triangles of cell (x, y); keeps the nearer hit below `tfar`.
// `holes`: the cell's tile has no-data samples, so the mask must be read (most tiles have none, and
// the mask is a cache miss per row of the tile).
bool intersect_cell(const Geometry& g, const RayPre& r, uint32_t x, uint32_t y, float tnear, float& tfar, CellHit& hit,
                    bool any, bool holes) {
  const float sx = g.hf.spacing_x, sy = g.hf.spacing_y;
  bool v10 = true, v01 = true;
  if (holes) {
    if (!g.valid(x, y) || !g.valid(x + 1, y + 1)) return false;  // both triangles use the diagonal
    v10 = g.valid(x + 1, y);
    v01 = g.valid(x, y + 1);
  }
  const float x0 = float(x) * sx, x1 = float(x + 1) * sx, y0 = float(y) * sy, y1 = float(y + 1) * sy;
  const Vec3 p00(x0, y0, g.z(x, y)), p11(x1, y1, g.z(x + 1, y + 1));
  bool found = false;
  float t, u, v;
  const uint32_t cell = y * g.hf.width + x;
  if (v10) {
    const Vec3 p10(x1, y0, g.z(x + 1, y));
    if (triangle(r, p00, p10, p11, tnear, tfar, t, u, v)) {
      tfar = t;
      hit = {t, u, v, 2 * cell, glm::cross(p10 - p00, p11 - p00)};
      found = true;
      if (any) return true;
    }
  }
  if (v01) {
    const Vec3 p01(x0, y1, g.z(x, y + 1));
    if (triangle(r, p00, p11, p01, tnear, tfar, t, u, v)) {
      tfar = t;
      hit = {t, u, v, 2 * cell + 1, glm::cross(p11 - p00, p01 - p00)};
      found = true;
    }
  }
  return found;
}

// Front-to-back walk of the min-max quadtree below tile node (ti, tj). `tfar` shrinks with each hit.
bool traverse_tile(const Geometry& g, const RayPre& r, uint32_t prim, float tnear, float& tfar, CellHit& hit,
                   bool any) {
  const uint32_t tile = g.tiles[prim];
  struct Entry {
    float t;
    uint32_t k, i, j;
  };
  Entry stack[64];
  int top = 0;
  const uint32_t kt = g.tile_level;
  const uint32_t tnx = g.levels[kt - 1].nx;
  const uint32_t ti = tile % tnx, tj = tile / tnx;
  stack[top++] = {tnear, kt, ti, tj};
  const uint32_t cw = g.hf.width - 1, ch = g.hf.height - 1;
  const float sx = g.hf.spacing_x, sy = g.hf.spacing_y;
  // Children order, nearest first: the ray's x and y signs pick the near half of each axis.
  const uint32_t fx = r.d[0] < 0.f, fy = r.d[1] < 0.f;
  const bool holes = g.tile_holes[tile];
  bool found = false;
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.t > tfar) continue;
    const uint32_t ck = e.k - 1;
    // Children of (i, j): (2i + a, 2j + b), clipped to the grid, far to near.
    const uint32_t order[4][2] = {{1u ^ fx, 1u ^ fy}, {1u ^ fx, fy}, {fx, 1u ^ fy}, {fx, fy}};
    if (ck == 0) {
      // The children are cells: test their triangles near to far (cheaper than a box per cell).
      for (int q = 3; q >= 0; --q) {
        const uint32_t ci = 2 * e.i + order[q][0], cj = 2 * e.j + order[q][1];
        if (ci >= cw || cj >= ch) continue;
        if (intersect_cell(g, r, ci, cj, tnear, tfar, hit, any, holes)) {
          found = true;
          if (any) return true;
        }
      }
      continue;
    }
    const uint32_t nx = g.levels[ck - 1].nx, ny = g.levels[ck - 1].ny;
    for (const auto& ab : order) {
      const uint32_t ci = 2 * e.i + ab[0], cj = 2 * e.j + ab[1];
      if (ci >= nx || cj >= ny) continue;
      float lo[3], hi[3];
      {
        float zl, zh;
        if (!sub_range(g, prim, ti, tj, ck, ci, cj, zl, zh)) continue;
        const uint32_t s = 1u << ck;
        lo[0] = float(ci * s) * sx - g.pad_xy;
        hi[0] = float(std::min((ci + 1) * s, cw)) * sx + g.pad_xy;
        lo[1] = float(cj * s) * sy - g.pad_xy;
        hi[1] = float(std::min((cj + 1) * s, ch)) * sy + g.pad_xy;
        lo[2] = zl - g.pad_z;
        hi[2] = zh + g.pad_z;
      }
      const float t = r.box(lo, hi, tnear, tfar);
      if (t == kInfinity) continue;
      NYTR_DCHECK(top < 64);
      stack[top++] = {t, ck, ci, cj};
    }
  }
  return found;
}

void tile_bounds(const Geometry& g, uint32_t tile, float lo[3], float hi[3]) {
  const uint32_t kt = g.tile_level, tnx = g.levels[kt - 1].nx, i = tile % tnx, j = tile / tnx, s = 1u << kt;
  float zl = 0, zh = 0;
  g.node_range(kt, i, j, zl, zh);
  lo[0] = float(i * s) * g.hf.spacing_x - g.pad_xy;
  hi[0] = float(std::min((i + 1) * s, g.hf.width - 1)) * g.hf.spacing_x + g.pad_xy;
  lo[1] = float(j * s) * g.hf.spacing_y - g.pad_xy;
  hi[1] = float(std::min((j + 1) * s, g.hf.height - 1)) * g.hf.spacing_y + g.pad_xy;
  lo[2] = zl - g.pad_z;
  hi[2] = zh + g.pad_z;
}

void bounds_fn(const RTCBoundsFunctionArguments* args) {
  const Geometry& g = *static_cast<const Geometry*>(args->geometryUserPtr);
  float lo[3], hi[3];
  tile_bounds(g, g.tiles[args->primID], lo, hi);
  RTCBounds* b = args->bounds_o;
  b->lower_x = lo[0];
  b->lower_y = lo[1];
  b->lower_z = lo[2];
  b->upper_x = hi[0];
  b->upper_y = hi[1];
  b->upper_z = hi[2];
}

void intersect_fn(const RTCIntersectFunctionNArguments* args) {
  const Geometry& g = *static_cast<const Geometry*>(args->geometryUserPtr);
  RTCRayHitN* rh = args->rayhit;
  RTCRayN* ray = RTCRayHitN_RayN(rh, args->N);
  RTCHitN* hitn = RTCRayHitN_HitN(rh, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const float o[3] = {RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i), RTCRayN_org_z(ray, args->N, i)};
    const float d[3] = {RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i), RTCRayN_dir_z(ray, args->N, i)};
    const RayPre r(o, d);
    float tfar = RTCRayN_tfar(ray, args->N, i);
    CellHit h;
    if (!traverse_tile(g, r, args->primID, RTCRayN_tnear(ray, args->N, i), tfar, h, false)) continue;
    RTCRayN_tfar(ray, args->N, i) = h.t;
    RTCHitN_Ng_x(hitn, args->N, i) = h.Ng.x;
    RTCHitN_Ng_y(hitn, args->N, i) = h.Ng.y;
    RTCHitN_Ng_z(hitn, args->N, i) = h.Ng.z;
    RTCHitN_u(hitn, args->N, i) = h.u;
    RTCHitN_v(hitn, args->N, i) = h.v;
    RTCHitN_primID(hitn, args->N, i) = h.primitive;
    RTCHitN_geomID(hitn, args->N, i) = args->geomID;
    RTCHitN_instID(hitn, args->N, i, 0) = args->context->instID[0];
  }
}

void occluded_fn(const RTCOccludedFunctionNArguments* args) {
  const Geometry& g = *static_cast<const Geometry*>(args->geometryUserPtr);
  RTCRayN* ray = args->ray;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const float o[3] = {RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i), RTCRayN_org_z(ray, args->N, i)};
    const float d[3] = {RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i), RTCRayN_dir_z(ray, args->N, i)};
    const RayPre r(o, d);
    float tfar = RTCRayN_tfar(ray, args->N, i);
    CellHit h;
    if (traverse_tile(g, r, args->primID, RTCRayN_tnear(ray, args->N, i), tfar, h, true))
      RTCRayN_tfar(ray, args->N, i) = -kInfinity;
  }
}

std::shared_ptr<Geometry> make_geometry(const HeightField& hf) {
  NYTR_CHECK(hf.width >= 2 && hf.height >= 2 && hf.heights && hf.pyramid);
  NYTR_CHECK(hf.spacing_x > 0 && hf.spacing_y > 0 && hf.z_scale > 0);
  auto g = std::make_shared<Geometry>();
  g->hf = hf;
  g->levels = heightmap::pyramid_layout(hf.width, hf.height);
  g->tile_level = std::clamp<uint32_t>(hf.tile_level, 1, uint32_t(g->levels.size()));
  const heightmap::PyramidLevel& T = g->levels[g->tile_level - 1];
  float zmax = 0;
  for (uint32_t j = 0; j < T.ny; ++j)
    for (uint32_t i = 0; i < T.nx; ++i) {
      float lo, hi;
      if (!g->node_range(g->tile_level, i, j, lo, hi)) continue;
      g->tiles.push_back(j * T.nx + i);
      zmax = std::max({zmax, std::fabs(lo), std::fabs(hi)});
    }
  // The compact sub-pyramids (see Geometry::sub).
  const uint32_t kt = g->tile_level;
  g->sub_nodes = 0;
  for (uint32_t k = kt - 1; k >= 1; --k) {
    g->sub_offset[k] = g->sub_nodes;
    g->sub_nodes += (1u << (kt - k)) * (1u << (kt - k));
  }
  g->sub.assign(2 * size_t(g->sub_nodes) * g->tiles.size(), 0);
  g->sub_base.assign(g->tiles.size(), 0.f);
  g->sub_step.assign(g->tiles.size(), 0.f);
  for (size_t prim = 0; prim < g->tiles.size(); ++prim) {
    const uint32_t ti = g->tiles[prim] % T.nx, tj = g->tiles[prim] / T.nx;
    float zmin = 0, zmax = 0;
    g->node_range(kt, ti, tj, zmin, zmax);
    float step = (zmax - zmin) / 255.f;
    while (dequantise(zmin, step, 255) < zmax) step = std::nextafter(step, INFINITY);
    g->sub_base[prim] = zmin;
    g->sub_step[prim] = step;
    for (uint32_t k = 1; k < kt; ++k) {
      const uint32_t side = 1u << (kt - k);
      const heightmap::PyramidLevel& L = g->levels[k - 1];
      for (uint32_t lj = 0; lj < side; ++lj)
        for (uint32_t li = 0; li < side; ++li) {
          uint8_t* q = &g->sub[2 * (prim * g->sub_nodes + g->sub_offset[k] + lj * side + li)];
          const uint32_t i = ti * side + li, j = tj * side + lj;
          float lo, hi;
          if (i >= L.nx || j >= L.ny || !g->node_range(k, i, j, lo, hi)) {
            q[0] = 255;  // empty: lo > hi
            q[1] = 0;
            continue;
          }
          // Outward rounding, checked on the very expression the traversal evaluates.
          uint32_t a = step > 0.f ? uint32_t(std::clamp(std::floor((lo - zmin) / step), 0.f, 255.f)) : 0u;
          while (a > 0 && dequantise(zmin, step, a) > lo) --a;
          uint32_t b = step > 0.f ? uint32_t(std::clamp(std::ceil((hi - zmin) / step), 0.f, 255.f)) : 0u;
          while (b < 255 && dequantise(zmin, step, b) < hi) ++b;
          NYTR_CHECK(dequantise(zmin, step, a) <= lo && dequantise(zmin, step, b) >= hi && a <= b);
          q[0] = uint8_t(a);
          q[1] = uint8_t(b);
        }
    }
  }
  // Tiles that hold a no-data sample (a tile's samples reach one past its cells on each axis).
  g->tile_holes.assign(size_t(T.nx) * T.ny, 0);
  if (hf.nodata) {
    const uint32_t s = 1u << g->tile_level;
    const uint64_t n = uint64_t(hf.width) * hf.height;
    for (uint64_t byte = 0; byte < heightmap::mask_bytes(n); ++byte) {
      if (!hf.nodata[byte]) continue;
      for (uint64_t i = byte * 8; i < std::min(n, byte * 8 + 8); ++i) {
        if (!is_nodata(hf.nodata, i)) continue;
        const uint32_t x = uint32_t(i % hf.width), y = uint32_t(i / hf.width);
        const uint32_t tx1 = std::min(x / s, T.nx - 1), ty1 = std::min(y / s, T.ny - 1);
        const uint32_t tx0 = x % s == 0 && x > 0 ? (x - 1) / s : tx1, ty0 = y % s == 0 && y > 0 ? (y - 1) / s : ty1;
        for (uint32_t ty = ty0; ty <= ty1; ++ty)
          for (uint32_t tx = tx0; tx <= tx1; ++tx) g->tile_holes[size_t(ty) * T.nx + tx] = 1;
      }
    }
  }
  // Float rounding of the culling boxes must never cull a triangle the exact test would hit.
  const float extent = std::max(float(hf.width) * hf.spacing_x, float(hf.height) * hf.spacing_y);
  g->pad_xy = 1e-6f * extent + 1e-4f * std::min(hf.spacing_x, hf.spacing_y);
  g->pad_z = 1e-6f * (zmax + extent);
  return g;
}

}  // namespace

uint32_t HeightfieldGeometry::add_to(EmbreeScene& scene, const HeightField& hf) {
  std::shared_ptr<Geometry> geometry = make_geometry(hf);
  return scene.add_geometry([geometry](void* device) -> void* {
    RTCGeometry g = rtcNewGeometry(static_cast<RTCDevice>(device), RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(geometry->tiles.size()));
    rtcSetGeometryUserData(g, geometry.get());
    rtcSetGeometryBoundsFunction(g, bounds_fn, nullptr);
    rtcSetGeometryIntersectFunction(g, intersect_fn);
    rtcSetGeometryOccludedFunction(g, occluded_fn);
    rtcCommitGeometry(g);
    return g;
  });
}

bool heightfield_triangle(const HeightField& hf, uint32_t primitive, Vec3& v0, Vec3& v1, Vec3& v2) {
  const uint32_t cell = primitive >> 1, x = cell % hf.width, y = cell / hf.width;
  if (x + 1 >= hf.width || y + 1 >= hf.height) return false;
  auto P = [&](uint32_t X, uint32_t Y) {
    return Vec3(float(X) * hf.spacing_x, float(Y) * hf.spacing_y, hf.heights[uint64_t(Y) * hf.width + X] * hf.z_scale);
  };
  auto ok = [&](uint32_t X, uint32_t Y) { return !is_nodata(hf.nodata, uint64_t(Y) * hf.width + X); };
  v0 = P(x, y);
  if (primitive & 1) {
    v1 = P(x + 1, y + 1);
    v2 = P(x, y + 1);
    return ok(x, y) && ok(x + 1, y + 1) && ok(x, y + 1);
  }
  v1 = P(x + 1, y);
  v2 = P(x + 1, y + 1);
  return ok(x, y) && ok(x + 1, y) && ok(x + 1, y + 1);
}

namespace {
// Vertex normal at sample (x, y) from central differences of its valid neighbours (one-sided at
// borders and next to holes).
Vec3 vertex_normal(const HeightField& hf, uint32_t x, uint32_t y) {
  auto h = [&](uint32_t X, uint32_t Y) { return hf.heights[uint64_t(Y) * hf.width + X] * hf.z_scale; };
  auto ok = [&](uint32_t X, uint32_t Y) { return !is_nodata(hf.nodata, uint64_t(Y) * hf.width + X); };
  auto slope = [&](bool has_lo, bool has_hi, float lo, float mid, float hi, float step) {
    if (has_lo && has_hi) return (hi - lo) / (2 * step);
    if (has_hi) return (hi - mid) / step;
    if (has_lo) return (mid - lo) / step;
    return 0.f;
  };
  const float c = h(x, y);
  const bool l = x > 0 && ok(x - 1, y), r = x + 1 < hf.width && ok(x + 1, y);
  const bool d = y > 0 && ok(x, y - 1), u = y + 1 < hf.height && ok(x, y + 1);
  const float dzdx = slope(l, r, l ? h(x - 1, y) : c, c, r ? h(x + 1, y) : c, hf.spacing_x);
  const float dzdy = slope(d, u, d ? h(x, y - 1) : c, c, u ? h(x, y + 1) : c, hf.spacing_y);
  return glm::normalize(Vec3(-dzdx, -dzdy, 1.f));
}
}  // namespace

HeightfieldSurface heightfield_surface(const HeightField& hf, const Hit& hit) {
  Vec3 v0, v1, v2;
  heightfield_triangle(hf, hit.primitive, v0, v1, v2);
  const uint32_t cell = hit.primitive >> 1, x = cell % hf.width, y = cell / hf.width;
  HeightfieldSurface s;
  s.P = (1.f - hit.u - hit.v) * v0 + hit.u * v1 + hit.v * v2;
  s.Ng = glm::normalize(glm::cross(v1 - v0, v2 - v0));
  // Position inside the cell: triangle 0 (p00, p10, p11) gives fx = u + v, fy = v; triangle 1
  // (p00, p11, p01) gives fx = u, fy = u + v.
  const float fx = std::clamp((hit.primitive & 1) ? hit.u : hit.u + hit.v, 0.f, 1.f);
  const float fy = std::clamp((hit.primitive & 1) ? hit.u + hit.v : hit.v, 0.f, 1.f);
  s.uv = Vec2((float(x) + fx) / float(hf.width - 1), (float(y) + fy) / float(hf.height - 1));
  if (hf.smooth_normals) {
    const Vec3 n = (1 - fx) * (1 - fy) * vertex_normal(hf, x, y) + fx * (1 - fy) * vertex_normal(hf, x + 1, y) +
                   (1 - fx) * fy * vertex_normal(hf, x, y + 1) + fx * fy * vertex_normal(hf, x + 1, y + 1);
    const float len = glm::length(n);
    s.N = len > 0 ? n / len : s.Ng;
  } else {
    s.N = s.Ng;
  }
  return s;
}

Bounds3 heightfield_bounds(const HeightField& hf) {
  const auto levels = heightmap::pyramid_layout(hf.width, hf.height);
  const float* root = hf.pyramid + 2 * levels.back().offset;
  Bounds3 b;
  if (root[0] > root[1]) return b;
  b.extend(Vec3(0, 0, root[0] * hf.z_scale));
  b.extend(Vec3(float(hf.width - 1) * hf.spacing_x, float(hf.height - 1) * hf.spacing_y, root[1] * hf.z_scale));
  return b;
}

}  // namespace nytr::intersect

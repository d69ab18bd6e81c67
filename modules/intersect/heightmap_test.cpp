// The heightmap intersector against a brute-force reference: every triangle of the grid tested in
// double precision (Moller-Trumbore), on random grids with no-data holes, random tile sizes, spacings
// and exaggerations, and random rays including grazing ones and rays from below.
#include "intersect/heightmap.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "heightmap/nyh.h"

using namespace nytr;
using namespace nytr::intersect;

namespace {

struct Grid {
  heightmap::HeightmapFile file;
  HeightField hf;
};

Grid random_grid(std::mt19937& rng, uint32_t w, uint32_t h, double hole_fraction, uint32_t tile_level) {
  std::uniform_real_distribution<float> U(0.f, 1.f);
  heightmap::HeightmapData d;
  d.width = w;
  d.height = h;
  d.heights.resize(uint64_t(w) * h);
  const float a = 3 * U(rng), b = 3 * U(rng), rough = U(rng);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      d.heights[y * w + x] = 5.f * std::sin(a * x * 0.3f) * std::cos(b * y * 0.2f) + rough * 4.f * (U(rng) - 0.5f);
  if (hole_fraction > 0) {
    d.nodata.assign(heightmap::mask_bytes(uint64_t(w) * h), 0);
    for (uint64_t i = 0; i < d.heights.size(); ++i)
      if (U(rng) < hole_fraction) heightmap::set_nodata(d.nodata, i);
    heightmap::set_nodata(d.nodata, 0);
    d.nodata[0] &= 0xfe;  // at least one valid sample
  }
  d.tile_level = tile_level;
  d.geo.spacing_x_m = 0.5 + 2 * U(rng);
  d.geo.spacing_y_m = 0.5 + 2 * U(rng);
  d.geo.exaggeration = 0.5 + 2 * U(rng);
  std::vector<uint8_t> bytes = heightmap::encode_heightmap(d);
  Grid g{heightmap::HeightmapFile::from_memory(bytes.data(), bytes.size()), {}};
  g.hf = HeightField::from_file(g.file);
  return g;
}

struct RefHit {
  double t = INFINITY;
  uint32_t primitive = 0;
  double u = 0, v = 0, edge = 0;  // edge: smallest barycentric (how close to an edge)
};

RefHit brute_force(const HeightField& hf, const Ray& ray) {
  RefHit best;
  const glm::dvec3 o(ray.o), d(ray.d);
  for (uint32_t y = 0; y + 1 < hf.height; ++y)
    for (uint32_t x = 0; x + 1 < hf.width; ++x)
      for (uint32_t tri = 0; tri < 2; ++tri) {
        uint32_t prim = 2 * (y * hf.width + x) + tri;
        Vec3 a, b, c;
        if (!heightfield_triangle(hf, prim, a, b, c)) continue;
        glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a), e2 = glm::dvec3(c) - glm::dvec3(a);
        glm::dvec3 p = glm::cross(d, e2);
        double det = glm::dot(e1, p);
        if (det == 0) continue;
        glm::dvec3 s = o - glm::dvec3(a);
        double u = glm::dot(s, p) / det;
        glm::dvec3 q = glm::cross(s, e1);
        double v = glm::dot(d, q) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        double t = glm::dot(e2, q) / det;
        if (t > ray.tmin && t < ray.tmax && t < best.t) best = {t, prim, u, v, std::min({u, v, 1 - u - v})};
      }
  return best;
}

Ray random_ray(std::mt19937& rng, const Bounds3& b) {
  std::uniform_real_distribution<float> U(0.f, 1.f);
  const Vec3 ext = b.extent();
  Ray r;
  const float kind = U(rng);
  if (kind < 0.4f) {  // from above towards a point of the grid
    r.o = b.lo + Vec3(U(rng), U(rng), 0) * ext * 1.2f - 0.1f * ext + Vec3(0, 0, ext.z + 5 + 10 * U(rng));
    Vec3 target = b.lo + Vec3(U(rng), U(rng), U(rng)) * ext;
    r.d = glm::normalize(target - r.o);
  } else if (kind < 0.7f) {  // grazing: nearly horizontal, at terrain height
    r.o = Vec3(b.lo.x - 1, b.lo.y + U(rng) * ext.y, b.lo.z + U(rng) * ext.z);
    if (U(rng) < 0.5f) r.o = Vec3(b.lo.x + U(rng) * ext.x, b.lo.y - 1, b.lo.z + U(rng) * ext.z);
    Vec3 target(b.lo.x + U(rng) * ext.x, b.lo.y + U(rng) * ext.y, b.lo.z + U(rng) * ext.z);
    r.d = target - r.o;
    r.d.z *= 0.05f;
    r.d = glm::normalize(r.d);
  } else if (kind < 0.8f) {  // vertical, up or down, some from below
    r.o = b.lo + Vec3(U(rng), U(rng), 0) * ext + Vec3(0, 0, U(rng) < 0.5f ? -3.f : ext.z + 3);
    r.d = Vec3(0, 0, r.o.z < b.lo.z ? 1.f : -1.f);
  } else {  // anywhere in the box, any direction, with a finite tmax
    r.o = b.lo + Vec3(U(rng), U(rng), U(rng)) * ext;
    float z = 2 * U(rng) - 1, phi = 2 * kPi * U(rng), s = std::sqrt(1 - z * z);
    r.d = Vec3(s * std::cos(phi), s * std::sin(phi), z);
    r.tmin = 0.01f;
    r.tmax = glm::length(ext) * U(rng);
  }
  return r;
}

}  // namespace

TEST(HeightmapIntersect, AgreesWithBruteForceOnRandomGrids) {
  std::mt19937 rng(12345);
  int rays = 0, hits = 0, edge_cases = 0;
  for (int grid = 0; grid < 24; ++grid) {
    std::uniform_int_distribution<uint32_t> side(2, 48);
    const uint32_t w = side(rng), h = side(rng);
    // No holes, sparse holes (most tiles have none: the mask is skipped there) and dense holes.
    Grid g = random_grid(rng, w, h, grid % 3 == 0 ? 0.0 : grid % 3 == 1 ? 0.01 : 0.15, 1 + grid % 4);
    g.hf.smooth_normals = grid % 2 == 0;
    EmbreeScene scene;
    scene.add_instance(HeightfieldGeometry::add_to(scene, g.hf), Mat4(1.f));
    scene.commit();
    const Bounds3 b = heightfield_bounds(g.hf);
    for (int k = 0; k < 600; ++k, ++rays) {
      const Ray ray = random_ray(rng, b);
      const RefHit ref = brute_force(g.hf, ray);
      Hit hit;
      const bool got = scene.intersect(ray, hit);
      const bool ref_hit = ref.t < INFINITY;
      // Occlusion agrees with the reference in every case where the hit is not at a triangle edge.
      const bool occ = scene.occluded(ray);
      if (got != ref_hit || occ != ref_hit) {
        // Only allowed when the reference hit lies on an edge/corner within float precision, or
        // at the ray's tmin/tmax.
        const bool ambiguous = ref_hit ? (ref.edge < 1e-4 || std::fabs(ref.t - ray.tmax) < 1e-3 * ref.t)
                                       : (got && std::fabs(hit.t - ray.tmax) < 1e-3f * hit.t);
        EXPECT_TRUE(ambiguous) << "grid " << grid << " ray " << k << ": intersect " << got << " occluded " << occ
                               << " reference " << ref_hit << " t " << ref.t << " edge " << ref.edge;
        ++edge_cases;
        continue;
      }
      if (!ref_hit) continue;
      ++hits;
      EXPECT_NEAR(hit.t, ref.t, 1e-4 * std::max(1.0, ref.t)) << "grid " << grid << " ray " << k;
      if (hit.primitive != ref.primitive) {
        // Two triangles at (nearly) the same distance: must be a shared edge.
        EXPECT_LT(ref.edge, 1e-3) << "grid " << grid << " ray " << k << " prim " << hit.primitive << " vs "
                                  << ref.primitive;
        ++edge_cases;
        continue;
      }
      EXPECT_EQ(hit.instance, 0u);
      EXPECT_NEAR(hit.u, ref.u, 1e-3);
      EXPECT_NEAR(hit.v, ref.v, 1e-3);
      const HeightfieldSurface s = heightfield_surface(g.hf, hit);
      const Vec3 p = ray.o + hit.t * ray.d;
      EXPECT_LT(glm::length(s.P - p), 1e-3f * std::max(1.f, hit.t));
      EXPECT_GT(s.Ng.z, 0.f);
      EXPECT_NEAR(glm::length(s.N), 1.f, 1e-4f);
      EXPECT_GE(s.uv.x, 0.f);
      EXPECT_LE(s.uv.x, 1.f);
      const uint32_t cell = hit.primitive >> 1;
      EXPECT_NEAR(s.uv.x * float(w - 1), p.x / g.hf.spacing_x, 1e-2f);
      EXPECT_NEAR(s.uv.y * float(h - 1), p.y / g.hf.spacing_y, 1e-2f);
      EXPECT_EQ(g.hf.cell_of(hit.primitive), cell);
    }
  }
  std::printf("rays %d hits %d edge cases %d\n", rays, hits, edge_cases);
  EXPECT_GT(hits, rays / 4);
  EXPECT_LT(edge_cases, rays / 200 + 1) << edge_cases << " of " << rays;
}

TEST(HeightmapIntersect, WatertightAcrossCellEdgesAndDiagonals) {
  // Vertical rays through every edge midpoint, corner and diagonal midpoint of a grid without
  // holes: none may slip through.
  std::mt19937 rng(7);
  Grid g = random_grid(rng, 17, 13, 0.0, 2);
  EmbreeScene scene;
  scene.add_instance(HeightfieldGeometry::add_to(scene, g.hf), Mat4(1.f));
  scene.commit();
  int missed = 0, n = 0;
  for (uint32_t y = 0; y < 2 * 12 + 1; ++y)
    for (uint32_t x = 0; x < 2 * 16 + 1; ++x) {
      const Vec3 p(0.5f * float(x) * g.hf.spacing_x, 0.5f * float(y) * g.hf.spacing_y, 100.f);
      Hit hit;
      Ray r{p, glm::normalize(Vec3(1e-3f, -2e-3f, -1.f))};
      if (x == 0 || y == 0 || x == 32 || y == 24) r.d = Vec3(0, 0, -1);  // stay on the grid
      missed += !scene.intersect(r, hit);
      ++n;
    }
  EXPECT_EQ(missed, 0) << "of " << n;
}

TEST(HeightmapIntersect, HolesLetRaysThroughAndInstancesShareTheSceneWithMeshes) {
  heightmap::HeightmapData d;
  d.width = d.height = 5;
  d.heights.assign(25, 1.f);
  d.nodata.assign(heightmap::mask_bytes(25), 0);
  heightmap::set_nodata(d.nodata, 2 * 5 + 2);  // the centre sample: the 8 triangles around it vanish
  d.tile_level = 1;
  std::vector<uint8_t> bytes = heightmap::encode_heightmap(d);
  heightmap::HeightmapFile f = heightmap::HeightmapFile::from_memory(bytes.data(), bytes.size());
  HeightField hf = HeightField::from_file(f, false);
  EmbreeScene scene;
  // A floor quad below (mesh, instance 0), the heightfield twice (instances 1 and 2).
  static const float quad[] = {-10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0, 0, 0, 0, 0};
  static const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
  scene.add_instance(scene.add_mesh(quad, 4, idx, 2), Mat4(1.f));
  const uint32_t terrain = HeightfieldGeometry::add_to(scene, hf);
  scene.add_instance(terrain, Mat4(1.f));
  scene.add_instance(terrain, glm::translate(Mat4(1.f), Vec3(0, 0, 5)));
  scene.commit();
  Hit hit;
  ASSERT_TRUE(scene.intersect(Ray{Vec3(0.5f, 0.5f, 3.f), Vec3(0, 0, -1)}, hit));
  EXPECT_EQ(hit.instance, 1u);
  EXPECT_NEAR(hit.t, 2.f, 1e-5f);
  EXPECT_EQ(hit.primitive >> 1, 0u);
  HeightfieldSurface s = heightfield_surface(hf, hit);
  EXPECT_NEAR(s.P.z, 1.f, 1e-6f);
  EXPECT_NEAR(s.uv.x, 0.5f / 4, 1e-6f);
  EXPECT_EQ(s.N, Vec3(0, 0, 1));
  // Through the hole at the centre, down to the floor.
  ASSERT_TRUE(scene.intersect(Ray{Vec3(2.1f, 1.95f, 3.f), Vec3(0, 0, -1)}, hit));
  EXPECT_EQ(hit.instance, 0u);
  EXPECT_NEAR(hit.t, 3.f, 1e-5f);
  // The raised instance, from above.
  ASSERT_TRUE(scene.intersect(Ray{Vec3(0.5f, 3.5f, 10.f), Vec3(0, 0, -1)}, hit));
  EXPECT_EQ(hit.instance, 2u);
  EXPECT_NEAR(hit.t, 4.f, 1e-5f);
  EXPECT_TRUE(scene.occluded(Ray{Vec3(0.5f, 3.5f, 10.f), Vec3(0, 0, -1), 0.f, 4.5f}));
  EXPECT_FALSE(scene.occluded(Ray{Vec3(0.5f, 3.5f, 10.f), Vec3(0, 0, -1), 0.f, 3.5f}));
  EXPECT_FALSE(scene.occluded(Ray{Vec3(2.f, 2.f, 3.f), Vec3(0, 0, -1), 0.f, 2.5f}));
  Bounds3 b = scene.bounds();
  EXPECT_NEAR(b.hi.z, 6.f, 1e-3f);
}

TEST(HeightmapIntersect, CoherentBatchesReachTheUserGeometry) {
  // Packets of rays through Embree's user-geometry callbacks give the single-ray hits.
  std::mt19937 rng(11);
  Grid g = random_grid(rng, 33, 29, 0.0, 3);
  EmbreeScene scene;
  scene.add_instance(HeightfieldGeometry::add_to(scene, g.hf), Mat4(1.f));
  scene.commit();
  const Bounds3 b = heightfield_bounds(g.hf);
  std::vector<Ray> rays(21);
  for (size_t i = 0; i < rays.size(); ++i) {
    const float a = float(i) / float(rays.size() - 1);
    // From above the grid's middle, fanning out across it and (the last ones) past its edge.
    const Vec3 o(0.5f * (b.lo.x + b.hi.x), 0.5f * (b.lo.y + b.hi.y), b.hi.z + 10.f);
    const Vec3 target(b.lo.x + a * 1.3f * (b.hi.x - b.lo.x), b.lo.y + 0.4f * (b.hi.y - b.lo.y), b.lo.z);
    rays[i] = Ray{o, glm::normalize(target - o)};
  }
  std::vector<Hit> hits(rays.size());
  std::vector<uint8_t> found(rays.size());
  scene.intersect_coherent(rays, hits, found);
  int hit_count = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    Hit one;
    const bool f = scene.intersect(rays[i], one);
    ASSERT_EQ(bool(found[i]), f) << "ray " << i;
    if (!f) continue;
    ++hit_count;
    EXPECT_EQ(hits[i].primitive, one.primitive);
    EXPECT_NEAR(hits[i].t, one.t, 1e-5f * one.t);
  }
  EXPECT_GT(hit_count, 10);
  EXPECT_LT(hit_count, int(rays.size())) << "no ray left the grid";
}

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <vector>

#include "intersect/intersector.h"

using namespace nytr;
using namespace nytr::intersect;

namespace {
// A unit quad in z = 0 (two triangles), with the padding Embree reads past the last vertex.
const float kPositions[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 0, 0};
const uint32_t kIndices[] = {0, 1, 2, 0, 2, 3};
}  // namespace

TEST(Embree, HitsMissesAndInstances) {
  EmbreeScene s;
  uint32_t mesh = s.add_mesh(kPositions, 4, kIndices, 2);
  s.add_instance(mesh, Mat4(1.f));
  s.add_instance(mesh, glm::translate(Mat4(1.f), Vec3(0, 0, 5)));
  s.commit();
  Ray r{Vec3(0.25f, 0.75f, -1.f), Vec3(0, 0, 1)};
  Hit h;
  ASSERT_TRUE(s.intersect(r, h));
  EXPECT_NEAR(h.t, 1.f, 1e-6f);
  EXPECT_EQ(h.instance, 0u);
  EXPECT_EQ(h.primitive, 1u);
  // Past the first quad, the instanced copy.
  Ray r2{Vec3(0.75f, 0.25f, 1.f), Vec3(0, 0, 1)};
  ASSERT_TRUE(s.intersect(r2, h));
  EXPECT_NEAR(h.t, 4.f, 1e-5f);
  EXPECT_EQ(h.instance, 1u);
  EXPECT_EQ(h.primitive, 0u);
  EXPECT_NEAR(h.u + h.v, 0.25f + 0.5f, 0.51f);
  Ray miss{Vec3(2.f, 2.f, -1.f), Vec3(0, 0, 1)};
  EXPECT_FALSE(s.intersect(miss, h));
  // Occlusion respects tmax.
  Ray shadow{Vec3(0.5f, 0.5f, -1.f), Vec3(0, 0, 1), 0.f, 0.5f};
  EXPECT_FALSE(s.occluded(shadow));
  shadow.tmax = 2.f;
  EXPECT_TRUE(s.occluded(shadow));
  Bounds3 b = s.bounds();
  EXPECT_NEAR(b.hi.z, 5.f, 1e-5f);
}

TEST(Embree, SinglePlacementsAreDirectGeometryWithStableInstanceIndices) {
  // Mesh 0 placed once with the identity (attached directly), mesh 1 twice (instanced): the hit's
  // instance index is always the add_instance() order.
  EmbreeScene s;
  uint32_t a = s.add_mesh(kPositions, 4, kIndices, 2);
  uint32_t b = s.add_mesh(kPositions, 4, kIndices, 2);
  uint32_t i0 = s.add_instance(b, glm::translate(Mat4(1.f), Vec3(0, 0, 2)));
  uint32_t i1 = s.add_instance(a, Mat4(1.f));
  uint32_t i2 = s.add_instance(b, glm::translate(Mat4(1.f), Vec3(0, 0, 4)));
  s.commit();
  EXPECT_EQ(i0, 0u);
  EXPECT_EQ(i1, 1u);
  EXPECT_EQ(i2, 2u);
  Hit h;
  ASSERT_TRUE(s.intersect(Ray{Vec3(0.5f, 0.4f, -1.f), Vec3(0, 0, 1)}, h));
  EXPECT_EQ(h.instance, 1u);
  ASSERT_TRUE(s.intersect(Ray{Vec3(0.5f, 0.4f, 1.f), Vec3(0, 0, 1)}, h));
  EXPECT_EQ(h.instance, 0u);
  ASSERT_TRUE(s.intersect(Ray{Vec3(0.5f, 0.4f, 3.f), Vec3(0, 0, 1)}, h));
  EXPECT_EQ(h.instance, 2u);
  EXPECT_NEAR(h.t, 1.f, 1e-5f);
}

TEST(Embree, CoherentBatchesGiveWhatSingleRaysGive) {
  // A direct quad and an instanced copy; batches of 1 to 19 rays (packets of eight and a part
  // packet), with hits on both, misses and a tmax that stops short.
  EmbreeScene s;
  uint32_t mesh = s.add_mesh(kPositions, 4, kIndices, 2);
  s.add_instance(mesh, Mat4(1.f));
  s.add_instance(mesh, glm::translate(Mat4(1.f), Vec3(0.5f, 0, 5)));
  s.commit();
  for (size_t n : {size_t(1), size_t(8), size_t(13), size_t(19)}) {
    std::vector<Ray> rays(n);
    for (size_t i = 0; i < n; ++i) {
      const float a = float(i) / float(n);
      rays[i] = Ray{Vec3(-0.4f + 1.9f * a, 0.3f + 0.5f * a, -1.f), glm::normalize(Vec3(0.01f * a, 0.02f, 1.f))};
      if (i % 5 == 4) rays[i].tmax = 0.5f;  // ends before the first quad
    }
    std::vector<Hit> hits(n);
    std::vector<uint8_t> found(n, 7);
    s.intersect_coherent(rays, hits, found);
    int hit_count = 0, second = 0;
    for (size_t i = 0; i < n; ++i) {
      Hit one;
      const bool f = s.intersect(rays[i], one);
      ASSERT_EQ(bool(found[i]), f) << "ray " << i << " of " << n;
      EXPECT_LE(found[i], 1u);
      if (!f) continue;
      ++hit_count;
      second += one.instance == 1;
      EXPECT_EQ(hits[i].instance, one.instance);
      EXPECT_EQ(hits[i].primitive, one.primitive);
      EXPECT_NEAR(hits[i].t, one.t, 1e-5f * one.t);
      EXPECT_NEAR(hits[i].u, one.u, 1e-5f);
      EXPECT_NEAR(hits[i].v, one.v, 1e-5f);
    }
    if (n >= 13) {
      EXPECT_GT(hit_count, 0);
      EXPECT_GT(second, 0) << "no ray reached the instanced copy";
      EXPECT_LT(hit_count, int(n)) << "no misses";
    }
  }
}

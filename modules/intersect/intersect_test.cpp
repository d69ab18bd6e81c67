#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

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

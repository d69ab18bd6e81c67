// Camera importance: raster_of inverts generate(), We and pdf_We are normalised densities over the
// film's directions (or the view plane), and sample_Wi agrees with both.
#include <gtest/gtest.h>

#include "sampling/hash.h"
#include "world/world.h"

using namespace nytr;
using namespace nytr::world;

namespace {

Camera make_camera(bool ortho) {
  scene::CameraDesc d;
  d.type = ortho ? "orthographic" : "perspective";
  d.position = Vec3(1, 2, 3);
  d.look_at = Vec3(0.5f, 1.5f, -2);
  d.up = Vec3(0.1f, 1, 0);
  d.fov = 50.f;
  d.ortho_height = 3.f;
  return Camera(d, 64, 48);
}

}  // namespace

TEST(CameraImportance, RasterOfInvertsGenerate) {
  for (bool ortho : {false, true}) {
    Camera c = make_camera(ortho);
    sampling::Pcg32 rng(1);
    for (int i = 0; i < 1000; ++i) {
      Vec2 f(rng.next_float() * 64.f, rng.next_float() * 48.f);
      intersect::Ray r = c.generate(f);
      Vec2 back;
      ASSERT_TRUE(c.raster_of(r, &back)) << ortho << " " << f.x << "," << f.y;
      EXPECT_NEAR(back.x, f.x, 2e-3f);
      EXPECT_NEAR(back.y, f.y, 2e-3f);
    }
    // Outside the film, behind the camera: nothing.
    intersect::Ray away = c.generate(Vec2(32, 24));
    away.d = -away.d;
    EXPECT_FALSE(c.raster_of(away, nullptr));
    EXPECT_EQ(c.We(away), 0.f);
  }
}

TEST(CameraImportance, PerspectiveImportanceIsNormalised) {
  // ∫ We cos θ dω over all directions = 1 and ∫ pdf_dir dω = 1: estimated with uniform sphere
  // directions (the film's directions are a small part of the sphere, so many samples).
  Camera c = make_camera(false);
  sampling::Pcg32 rng(2);
  const int n = 2000000;
  double sum_w = 0, sum_p = 0, sum_w2 = 0;
  for (int i = 0; i < n; ++i) {
    float z = 1.f - 2.f * rng.next_float(), phi = 2.f * kPi * rng.next_float();
    float r = std::sqrt(std::max(0.f, 1.f - z * z));
    intersect::Ray ray;
    ray.o = c.position;
    ray.d = Vec3(r * std::cos(phi), r * std::sin(phi), z);
    float we = c.We(ray);
    float pp, pd;
    c.pdf_We(ray, &pp, &pd);
    double w = double(we) * glm::dot(ray.d, c.forward) * 4.0 * kPi;
    sum_w += w;
    sum_w2 += w * w;
    sum_p += double(pd) * 4.0 * kPi;
    if (we > 0.f) {
      EXPECT_EQ(pp, 1.f);
      EXPECT_NEAR(pd, we * glm::dot(ray.d, c.forward), 1e-5f * pd);
    }
  }
  double mean = sum_w / n, se = std::sqrt((sum_w2 / n - mean * mean) / n);
  EXPECT_NEAR(mean, 1.0, 4.5 * se);
  EXPECT_NEAR(sum_p / n, 1.0, 4.5 * se);
  EXPECT_LT(se, 0.01);
}

TEST(CameraImportance, SampleWiAgreesWithWe) {
  for (bool ortho : {false, true}) {
    Camera c = make_camera(ortho);
    sampling::Pcg32 rng(3);
    int seen = 0;
    for (int i = 0; i < 2000; ++i) {
      Vec2 f(rng.next_float() * 64.f, rng.next_float() * 48.f);
      intersect::Ray r = c.generate(f);
      float t = 0.5f + 10.f * rng.next_float();
      Vec3 p = r.o + r.d * t;
      auto s = c.sample_Wi(p);
      ASSERT_TRUE(s) << i;
      ++seen;
      EXPECT_NEAR(s->film.x, f.x, 5e-3f);
      EXPECT_NEAR(s->film.y, f.y, 5e-3f);
      EXPECT_NEAR(s->dist, t, 1e-4f * t);
      EXPECT_NEAR(glm::dot(s->wi, -r.d), 1.f, 1e-5f);
      EXPECT_NEAR(s->Wi, c.We(r), 1e-4f * s->Wi);
      if (ortho) {
        EXPECT_EQ(s->pdf, 1.f);
        EXPECT_NEAR(s->Wi * c.film_area(), 1.f, 1e-5f);
      } else {
        EXPECT_NEAR(s->pdf, t * t / glm::dot(r.d, c.forward), 1e-3f * s->pdf);
      }
    }
    EXPECT_EQ(seen, 2000);
    // Behind the camera: not seen.
    EXPECT_FALSE(c.sample_Wi(c.position - c.forward * 2.f).has_value());
  }
}

TEST(CameraImportance, OrthographicDensities) {
  Camera c = make_camera(true);
  intersect::Ray r = c.generate(Vec2(10.5f, 20.25f));
  float pp, pd;
  c.pdf_We(r, &pp, &pd);
  EXPECT_EQ(pd, 1.f);
  EXPECT_NEAR(pp, 1.f / (3.f * 3.f * 64.f / 48.f), 1e-6f);
  EXPECT_NEAR(c.We(r), pp, 1e-7f);
  // A ray not along forward cannot leave an orthographic camera.
  r.d = glm::normalize(r.d + c.right * 0.1f);
  EXPECT_EQ(c.We(r), 0.f);
}

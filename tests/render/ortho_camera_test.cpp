// The orthographic camera: parallel rays, a view `height` scene units tall, pixel (0, 0) top-left.
#include <gtest/gtest.h>

#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

TEST(OrthographicCamera, PixelsMapToAUniformGrid) {
  ScratchDir dir;
  geometry::write_geometry(dir / "plane.nyg", plane_y(-50, 50, -50, 50, 0.0, lambert_tree(0.5, 0.5, 0.5)));
  // Looking straight down (-y) with +z up in the image: right = forward x up = (0,-1,0) x (0,0,1) = (-1,0,0).
  write_text(dir / "s.json", R"({
    "camera": {"type": "orthographic", "position": [3, 10, -2], "look_at": [3, 0, -2], "up": [0, 0, 1], "height": 8},
    "film": {"width": 40, "height": 20, "spp": 16},
    "lights": [{"type": "directional", "direction": [0, -1, 0], "irradiance": 1}],
    "objects": [{"geometry": "plane.nyg"}]
  })");
  ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage img = film::read_exr(dir / "o.exr");
  const auto& px = channel(img, "P.X");
  const auto& pz = channel(img, "P.Z");
  const auto& depth = channel(img, "depth.Z");
  const float pixel = 8.f / 20.f;  // scene units per pixel, both axes
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 40; ++x) {
      size_t i = size_t(y) * 40 + size_t(x);
      // The mean of 16 jittered positions in the pixel: within a third of a pixel of its centre.
      EXPECT_NEAR(px[i], 3.f - (float(x) + 0.5f - 20.f) * pixel, 0.34f * pixel) << x << "," << y;
      EXPECT_NEAR(pz[i], -2.f + (10.f - float(y) - 0.5f) * pixel, 0.34f * pixel) << x << "," << y;
      EXPECT_NEAR(depth[i], 10.f, 1e-4f);  // parallel rays: the same depth everywhere
    }
  // Lambert 0.5 under irradiance 1 at normal incidence: radiance 0.5 / pi, exactly, per sample.
  EXPECT_NEAR(channel(img, "R")[0], 0.5f / kPi, 1e-5f);
}

// Terrain texture nodes on a real heightmap render: elevation through a hypsometric ramp, and an
// image draped over the DEM (uv spans the grid, v north: the image's top row is the north edge),
// checked pixel by pixel in a top-down orthographic view against what each pixel sees.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "heightmap/nyh.h"
#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

constexpr uint32_t kN = 65;       // samples a side
constexpr double kSpacing = 1.0;  // metres: the DEM spans 64 m x 64 m

// Height: rises 1 m per metre eastwards, from 100 m.
float height_at(double x_m) { return float(100.0 + x_m); }

std::string write_dem(const ScratchDir& dir) {
  heightmap::HeightmapData data;
  data.width = data.height = kN;
  data.geo.spacing_x_m = data.geo.spacing_y_m = kSpacing;
  data.heights.resize(size_t(kN) * kN);
  for (uint32_t y = 0; y < kN; ++y)
    for (uint32_t x = 0; x < kN; ++x) data.heights[size_t(y) * kN + x] = height_at(x * kSpacing);
  data.nodata.assign(heightmap::mask_bytes(kN * kN), 0);
  data.source_path = "synthetic";
  data.source_hash = "0000000000000000";
  std::string nyh = dir / "dem.nyh";
  heightmap::write_heightmap(nyh, data);
  return nyh;
}

// A top-down map view of the 64 m square (x east, y north, z up): 32 x 32 pixels of 2 m.
film::ExrImage render_map(const ScratchDir& dir, const std::string& material) {
  write_text(dir / "s.json", R"({
    "camera": {"type": "orthographic", "position": [32, 32, 1000], "look_at": [32, 32, 0], "up": [0, 1, 0], "height": 64},
    "film": {"width": 32, "height": 32, "spp": 4},
    "lights": [{"type": "environment", "radiance": 1}],
    "objects": [{"geometry": "dem.nyh", "material": "m"}],
    "materials": {"m": )" + material +
                                 R"(}
  })");
  ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q"});
  EXPECT_EQ(r.code, 0) << r.err;
  return film::read_exr(dir / "o.exr");
}

}  // namespace

TEST(TerrainTextures, ElevationThroughARamp) {
  ScratchDir dir;
  write_dem(dir);
  // Elevation 100..164 m mapped onto black..white: albedo = (h - 100) / 64 = x / 64.
  film::ExrImage img = render_map(dir, R"({"nodes": {"e": {"type": "elevation"},
      "r": {"type": "ramp", "input": "e", "min": 100, "max": 164},
      "d": {"type": "lambert", "color": "r"}}, "output": "d"})");
  const auto& a = channel(img, "albedo.G");
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      // The camera's right is east: pixel x covers [2x, 2x + 2) metres east.
      double expect = (2.0 * x + 1.0) / 64.0;
      EXPECT_NEAR(a[size_t(y) * 32 + size_t(x)], expect, 0.02) << x << "," << y;
    }
}

TEST(TerrainTextures, DrapedImageLandsOnItsQuadrants) {
  ScratchDir dir;
  write_dem(dir);
  // A 2x2 image, row 0 at the top (north): NW red, NE green, SW blue, SE white.
  const float px[] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  auto out = OIIO::ImageOutput::create(dir / "drape.exr");
  ASSERT_TRUE(out->open(dir / "drape.exr", OIIO::ImageSpec(2, 2, 3, OIIO::TypeDesc::FLOAT)) &&
              out->write_image(OIIO::TypeDesc::FLOAT, px) && out->close());
  film::ExrImage img = render_map(dir, R"({"nodes": {"t": {"type": "image_texture", "file": "drape.exr",
      "interpolation": "closest", "wrap": "clamp"}, "d": {"type": "lambert", "color": "t"}}, "output": "d"})");
  auto at = [&](int x, int y) {
    size_t i = size_t(y) * 32 + size_t(x);
    return Color(channel(img, "albedo.R")[i], channel(img, "albedo.G")[i], channel(img, "albedo.B")[i]);
  };
  // Pixel row 0 is the top of the map view: north.
  EXPECT_EQ(at(4, 4), Color(1, 0, 0));
  EXPECT_EQ(at(27, 4), Color(0, 1, 0));
  EXPECT_EQ(at(4, 27), Color(0, 0, 1));
  EXPECT_EQ(at(27, 27), Color(1, 1, 1));
}

TEST(TerrainTextures, SlopeAndAspectOfATiltedPlane) {
  ScratchDir dir;
  write_dem(dir);
  // The terrain rises eastwards at 45 degrees: slope 45, and it faces (downhill) west, aspect 270.
  film::ExrImage slope = render_map(dir, R"({"nodes": {"s": {"type": "slope"},
      "r": {"type": "ramp", "input": "s", "min": 0, "max": 90}, "d": {"type": "lambert", "color": "r"}}, "output": "d"})");
  EXPECT_NEAR(channel(slope, "albedo.G")[16 * 32 + 16], 0.5, 1e-3);
  film::ExrImage aspect = render_map(dir, R"({"nodes": {"s": {"type": "aspect"},
      "r": {"type": "ramp", "input": "s", "min": 0, "max": 360}, "d": {"type": "lambert", "color": "r"}}, "output": "d"})");
  EXPECT_NEAR(channel(aspect, "albedo.G")[16 * 32 + 16], 0.75, 1e-3);
}

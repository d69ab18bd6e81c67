// Image textures are filtered over the ray footprint (docs/RENDERING.md): a plane far away whose
// texture is a one-texel checker renders as its mean grey in every pixel (point sampling would
// give black or white pixels), close up it keeps its contrast; a .tx file made by maketx renders
// as its source image.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

// An n x n checker of cells `cell` texels wide.
void write_checker(const std::string& path, int n, int cell = 1, bool linear = true) {
  std::vector<unsigned char> px(size_t(n) * size_t(n) * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c)
        px[(size_t(y) * size_t(n) + size_t(x)) * 3 + size_t(c)] = ((x / cell + y / cell) & 1) ? 255 : 0;
  auto out = OIIO::ImageOutput::create(path);
  OIIO::ImageSpec spec(n, n, 3, OIIO::TypeDesc::UINT8);
  if (linear) spec.attribute("oiio:ColorSpace", "linear");
  ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, px.data()) && out->close());
}

struct Stats {
  double mean = 0, sd = 0;
};

Stats stats_of(const std::vector<float>& v) {
  Stats s;
  for (float x : v) s.mean += x;
  s.mean /= double(v.size());
  for (float x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / double(v.size()));
  return s;
}

// A 2x2 plane at y = 0 with the texture (uv 0..1 over it), seen straight down by an orthographic
// camera `view` units wide, 64x64 pixels, 1 sample per pixel; returns the albedo channel (the
// texture value at the first hit, without lighting noise).
std::vector<float> render_plane(const ScratchDir& dir, const std::string& texture, double view,
                                const std::string& name) {
  geometry::MeshData plane = plane_y(-1, 1, -1, 1, 0.0,
                                     R"({"nodes": {"t": {"type": "image_texture", "file": ")" + texture +
                                         R"("}, "d": {"type": "lambert", "color": "t"}}, "output": "d"})");
  plane.uvs = {0, 0, 0, 1, 1, 1, 1, 0};  // u along x, v along z
  geometry::write_geometry(dir / (name + ".nyg"), plane);
  write_text(dir / (name + ".json"), R"({
    "camera": {"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "height": )" +
                                         std::to_string(view) + R"(},
    "film": {"width": 64, "height": 64, "spp": 1},
    "lights": [{"type": "environment", "radiance": 1}],
    "objects": [{"geometry": ")" + name + R"(.nyg"}]
  })");
  ToolRun r = render({dir / (name + ".json"), "-o", dir / (name + ".exr"), "-q"});
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return {};
  return channel(film::read_exr(dir / (name + ".exr")), "albedo.G");
}

}  // namespace

TEST(TextureFiltering, MinifiedCheckerIsItsMeanAndMagnifiedKeepsContrast) {
  ScratchDir dir;
  write_checker(dir / "checker.png", 1024);
  // 2 scene units = 1024 texels over 64 pixels: 16 texels per pixel.
  Stats far = stats_of(render_plane(dir, dir / "checker.png", 2.0, "far"));
  EXPECT_NEAR(far.mean, 0.5, 0.02);
  EXPECT_LT(far.sd, 0.05) << "minified texture not filtered";
  // Cells of 8 texels seen at one texel per pixel: a footprint of one texel keeps the cells sharp
  // (a point-sampled image has sd 0.5; a footprint much wider than a texel would blur them grey).
  write_checker(dir / "cells.png", 1024, 8);
  Stats near = stats_of(render_plane(dir, dir / "cells.png", 2.0 / 16.0, "near"));
  EXPECT_NEAR(near.mean, 0.5, 0.1);
  EXPECT_GT(near.sd, 0.4) << "texture at one texel per pixel lost its contrast";
}

TEST(TextureFiltering, MaketxFilesRenderAsTheirSource) {
  ScratchDir dir;
  write_checker(dir / "checker.png", 256, 4, false);  // sRGB, as colour textures usually are
  std::string cmd =
      "maketx " + shell_quote(dir / "checker.png") + " -o " + shell_quote(dir / "checker.tx") + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "maketx (openimageio-tools, installed by scripts/setup.sh) failed";
  std::vector<float> png = render_plane(dir, dir / "checker.png", 0.5, "png");
  std::vector<float> tx = render_plane(dir, dir / "checker.tx", 0.5, "tx");
  ASSERT_EQ(png.size(), tx.size());
  for (size_t i = 0; i < png.size(); ++i) EXPECT_NEAR(png[i], tx[i], 2e-3f) << i;
}

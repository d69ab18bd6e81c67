// The light breakdown that nytr-render writes for path C (film.effect_channels; the channel list
// is modules/effector/README.md's): its identities with direct/indirect per pixel, the split by
// lobe (Lambert all diffuse, a mirror all specular, Phong by its kd and ks), and the unshadowed
// direct light (equal to direct outside a shadow under a delta light, the full light inside it).
#include <gtest/gtest.h>

#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

// A floor plane with a small occluding square above its middle, under a directional light and a
// dim environment, seen from above.
film::ExrImage render_floor(const ScratchDir& dir, const std::string& floor_material, bool fx = true, bool env = true) {
  geometry::write_geometry(dir / "floor.nyg", plane_y(-10, 10, -10, 10, 0.0, floor_material));
  geometry::write_geometry(dir / "blocker.nyg", plane_y(-1, 1, -1, 1, 2.0, lambert_tree(0.5, 0.5, 0.5)));
  write_text(dir / "s.json", R"({
    "camera": {"type": "orthographic", "position": [0, 10, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "height": 8},
    "film": {"width": 32, "height": 32, "spp": 16, "effect_channels": )" +
                                 std::string(fx ? "true" : "false") + R"(},
    "lights": [{"type": "directional", "direction": [0, -1, 0], "irradiance": 2})" +
                                 std::string(env ? R"(, {"type": "environment", "radiance": 0.1})" : "") + R"(],
    "objects": [{"geometry": "floor.nyg"}, {"geometry": "blocker.nyg"}]
  })");
  ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q"});
  EXPECT_EQ(r.code, 0) << r.err;
  return film::read_exr(dir / "o.exr");
}

// A channel at pixel (x, y), row 0 at the top. Pixel (2, 2) sees the floor beside the blocker.
float at(const film::ExrImage& img, const std::string& ch, int x, int y) {
  return channel(img, ch)[size_t(y) * 32 + size_t(x)];
}

}  // namespace

TEST(LightBreakdown, SumsToDirectAndIndirectPerPixel) {
  ScratchDir dir;
  // No environment: the directional (delta) light is the only direct light, so the direct parts
  // below are exact per sample.
  film::ExrImage img = render_floor(
      dir, R"({"nodes": {"p": {"type": "phong", "diffuse": 0.5, "specular": 0.3, "exponent": 20}}, "output": "p"})",
      true, false);
  for (const char* c : {".R", ".G", ".B"})
    for (size_t i = 0; i < 32 * 32; ++i) {
      float dd = channel(img, std::string("fx.direct_diffuse") + c)[i],
            ds = channel(img, std::string("fx.direct_specular") + c)[i];
      float id = channel(img, std::string("fx.indirect_diffuse") + c)[i],
            is = channel(img, std::string("fx.indirect_specular") + c)[i];
      EXPECT_NEAR(dd + ds, channel(img, std::string("direct") + c)[i],
                  1e-5f + 1e-4f * channel(img, std::string("direct") + c)[i]);
      EXPECT_NEAR(id + is, channel(img, std::string("indirect") + c)[i],
                  1e-5f + 1e-4f * channel(img, std::string("indirect") + c)[i]);
    }
  // Phong under a light straight above, seen straight down (the mirror direction): the diffuse
  // part of the direct light is kd E / pi exactly (a delta light), the glossy part ks E (n+2)/(2pi).
  EXPECT_NEAR(at(img, "fx.direct_diffuse.G", 2, 2), 0.5f * 2.f / kPi, 1e-4f);
  EXPECT_NEAR(at(img, "fx.direct_specular.G", 2, 2), 0.3f * 2.f * 22.f / (2.f * kPi), 1e-3f);
  EXPECT_NEAR(at(img, "fx.albedo.G", 2, 2), 0.5f, 1e-6f);  // the view response's diffuse reflectance
}

TEST(LightBreakdown, LambertIsAllDiffuseAndAMirrorAllSpecular) {
  ScratchDir dir;
  film::ExrImage lam = render_floor(dir, lambert_tree(0.6, 0.6, 0.6));
  for (size_t i = 0; i < 32 * 32; ++i) {
    EXPECT_EQ(channel(lam, "fx.direct_specular.G")[i], 0.f);
    EXPECT_EQ(channel(lam, "fx.indirect_specular.G")[i], 0.f);
  }
  ScratchDir dir2;
  film::ExrImage mir = render_floor(dir2, R"({"nodes": {"m": {"type": "mirror"}}, "output": "m"})");
  double spec = 0;
  for (size_t i = 0; i < 32 * 32; ++i) {
    int x = int(i % 32), y = int(i / 32);
    if (x >= 11 && x <= 20 && y >= 11 && y <= 20) continue;  // the (Lambert) blocker is seen there
    EXPECT_EQ(channel(mir, "fx.direct_diffuse.G")[i], 0.f);
    EXPECT_EQ(channel(mir, "fx.indirect_diffuse.G")[i], 0.f);
    spec += channel(mir, "fx.direct_specular.G")[i];
  }
  EXPECT_GT(spec, 0.0);  // the mirror shows the environment: light scattered once, specularly
}

TEST(LightBreakdown, UnshadowedIsTheDirectLightWithoutShadows) {
  ScratchDir dir;
  // Slanted light: the blocker's shadow falls beside it, at x in [-3, -1] on the floor (light
  // travelling towards -x: direction (-1, -1, 0), blocker at height 2 spanning x in [-1, 1]).
  geometry::write_geometry(dir / "floor.nyg", plane_y(-10, 10, -10, 10, 0.0, lambert_tree(0.5, 0.5, 0.5)));
  geometry::write_geometry(dir / "blocker.nyg", plane_y(-1, 1, -1, 1, 2.0, lambert_tree(0.5, 0.5, 0.5)));
  write_text(dir / "s.json", R"({
    "camera": {"type": "orthographic", "position": [0, 10, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "height": 8},
    "film": {"width": 32, "height": 32, "spp": 4, "effect_channels": true},
    "lights": [{"type": "directional", "direction": [-1, -1, 0], "irradiance": 2}],
    "objects": [{"geometry": "floor.nyg"}, {"geometry": "blocker.nyg"}]
  })");
  ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage img = film::read_exr(dir / "o.exr");
  // Image x runs towards -x in the scene (right = forward x up = (0,-1,0) x (0,0,1) = (-1,0,0)):
  // pixel px covers scene x = 4 - (px + 0.5) / 4. The shadow x in [-3, -1] is pixels 20..27.
  // Irradiance on the floor: E cos 45 = sqrt 2; radiance 0.5 sqrt 2 / pi.
  const float lit = 0.5f * std::sqrt(2.f) / kPi;
  for (int y = 0; y < 32; ++y) {
    if (y < 13 || y > 18) continue;  // the rows the blocker covers in z ([-1, 1] is rows 12..19)
    EXPECT_NEAR(at(img, "fx.unshadowed.G", 24, y), lit, 1e-4f) << y;  // in the shadow: the light as if unblocked
    EXPECT_NEAR(at(img, "direct.G", 24, y), 0.f, 1e-6f) << y;
    EXPECT_NEAR(at(img, "fx.unshadowed.G", 30, y), at(img, "direct.G", 30, y), 1e-6f) << y;  // lit: the same
    EXPECT_NEAR(at(img, "direct.G", 30, y), lit, 1e-4f) << y;
  }
}

TEST(LightBreakdown, OffByDefault) {
  ScratchDir dir;
  film::ExrImage img = render_floor(dir, lambert_tree(0.5, 0.5, 0.5), false);
  EXPECT_EQ(img.channels.count("fx.direct_diffuse.R"), 0u);
  EXPECT_EQ(img.channels.count("direct.R"), 1u);
}

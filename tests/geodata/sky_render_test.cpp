// The physical sky through the real nytr-render: a flat lambertian heightmap under sky and sun
// has the closed-form radiance ρ/π · (E_sky + E_sun sin(elevation)), with the sky's horizontal
// irradiance E_sky from its tabulation (itself tested against a quadrature of Preetham's model in
// modules/lights/sky_test.cpp); light groups split the two. Also: a sun placed by date and time,
// and a sun below the horizon.
#include <gtest/gtest.h>

#include <cmath>

#include "heightmap/nyh.h"
#include "lights/sky.h"
#include "lights/solar_position.h"
#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

void write_flat(const std::string& path) {
  heightmap::HeightmapData d;
  d.width = d.height = 9;
  d.heights.assign(81, 5.f);
  d.geo.spacing_x_m = d.geo.spacing_y_m = 100.0;
  d.source_path = "flat";
  heightmap::write_heightmap(path, d);
}

std::string scene(const std::string& sun, int seed) {
  return R"({
    "camera": {"type": "orthographic", "position": [400, 400, 100], "look_at": [400, 400, 0], "up": [0, 1, 0], "height": 300},
    "film": {"width": 12, "height": 12, "spp": 64},
    "seed": )" +
         std::to_string(seed) + R"(,
    "lights": [{"name": "day", "type": "sky", "turbidity": 3, "up": [0, 0, 1], "scale": 0.01, "resolution": 256,
                "sun": )" +
         sun + R"(}],
    "objects": [{"geometry": "flat.nyh", "material": "white"}],
    "materials": {"white": {"nodes": {"d": {"type": "lambert", "color": 0.5}}, "output": "d"}},
    "light_groups": {"skylight": ["day"], "sunlight": ["day/sun"]}
  })";
}

// Mean over pixels and seeds of one channel, with its standard error (seeds x pixels independent).
struct Estimate {
  double mean = 0, stderr_ = 0;
};
Estimate estimate(const std::vector<film::ExrImage>& imgs, const std::string& ch) {
  std::vector<double> v;
  for (const auto& im : imgs)
    for (float x : channel(im, ch)) v.push_back(x);
  Estimate e;
  for (double x : v) e.mean += x;
  e.mean /= double(v.size());
  double var = 0;
  for (double x : v) var += (x - e.mean) * (x - e.mean);
  e.stderr_ = std::sqrt(var / double(v.size() - 1) / double(v.size()));
  return e;
}

std::vector<film::ExrImage> render_seeds(const ScratchDir& dir, const std::string& sun) {
  std::vector<film::ExrImage> imgs;
  for (int seed = 0; seed < 4; ++seed) {
    write_text(dir / "s.json", scene(sun, seed));
    ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q", "--no-preview"});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    imgs.push_back(film::read_exr(dir / "o.exr"));
  }
  return imgs;
}

void expect_plane_radiance(const std::vector<film::ExrImage>& imgs, double elevation) {
  lights::SkySettings s;
  s.turbidity = 3;
  s.sun_azimuth_deg = 200;  // the azimuth does not change a horizontal plane's irradiance
  s.sun_elevation_deg = elevation;
  s.width = 256;
  lights::Sky sky = lights::make_sky(s);
  const double k = 0.5 / kPi * 0.01;  // albedo / π × scale
  const Color sky_L = sky.sky_irradiance * float(k);
  const Color sun_L = sky.sun_irradiance * float(k * std::sin(elevation * kPi / 180.0));
  const char* c[3] = {"R", "G", "B"};
  for (int i = 0; i < 3; ++i) {
    Estimate e_sky = estimate(imgs, std::string("light.skylight.") + c[i]);
    Estimate e_sun = estimate(imgs, std::string("light.sunlight.") + c[i]);
    // 4.5 standard errors: a false failure about once in 10^5 runs per comparison.
    EXPECT_NEAR(e_sky.mean, sky_L[i], 4.5 * e_sky.stderr_ + 1e-6) << c[i];
    EXPECT_NEAR(e_sun.mean, sun_L[i], 4.5 * e_sun.stderr_ + 1e-6) << c[i];
    std::printf("%s: sky %.6f ± %.6f (expected %.6f), sun %.6f ± %.6f (expected %.6f)\n", c[i], e_sky.mean,
                e_sky.stderr_, sky_L[i], e_sun.mean, e_sun.stderr_, sun_L[i]);
  }
}

}  // namespace

TEST(SkyRender, FlatGroundMatchesTheClosedForm) {
  ScratchDir dir;
  write_flat(dir / "flat.nyh");
  expect_plane_radiance(render_seeds(dir, R"({"azimuth": 200, "elevation": 35})"), 35.0);
}

TEST(SkyRender, SunFromPlaceAndTime) {
  ScratchDir dir;
  write_flat(dir / "flat.nyh");
  const lights::SunAngles a = lights::solar_position(39.742476, -105.1786, {2003, 10, 17, 12, 30, 30, -7});
  expect_plane_radiance(
      render_seeds(
          dir,
          R"({"latitude": 39.742476, "longitude": -105.1786, "date": "2003-10-17", "time": "12:30:30", "utc_offset": -7})"),
      a.elevation_deg);
}

TEST(SkyRender, SunBelowTheHorizonIsAnInputError) {
  ScratchDir dir;
  write_flat(dir / "flat.nyh");
  write_text(
      dir / "s.json",
      scene(R"({"latitude": 39.74, "longitude": -105.18, "date": "2003-10-17", "time": "02:00", "utc_offset": -7})",
            0));
  ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("s.json:/lights/0/sun: the sun is below the horizon"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.exr"));
}

TEST(SkyRender, OneEnvironmentPerScene) {
  ScratchDir dir;
  write_flat(dir / "flat.nyh");
  std::string s = scene(R"({"azimuth": 0, "elevation": 30})", 0);
  s.replace(s.find("\"lights\": ["), 11, R"("lights": [{"type": "environment", "radiance": 1}, )");
  write_text(dir / "s.json", s);
  ToolRun r = render({dir / "s.json", "-o", dir / "o.exr", "-q"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("/lights/1: a scene has at most one environment light"), std::string::npos) << r.err;
}

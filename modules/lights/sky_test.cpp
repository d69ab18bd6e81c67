// Solar position against published reference values, the Preetham sky against its defining
// equations and against physical magnitudes, and the tabulated sky map's frame and ground.
#include "lights/sky.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lights/lights.h"
#include "lights/solar_position.h"
#include "pbs/material.h"
#include "sampling/spherical.h"

using namespace nytr;
using namespace nytr::lights;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

TEST(SolarPosition, JulianDay) {
  // Meeus, Astronomical Algorithms, ch. 7: J2000.0 and example 7.a (1957 October 4.81).
  EXPECT_DOUBLE_EQ(julian_day({2000, 1, 1, 12, 0, 0, 0}), 2451545.0);
  EXPECT_NEAR(julian_day({1957, 10, 4, 19, 26, 24, 0}), 2436116.31, 1e-6);
  // Reda & Andreas 2008, table A5.1: 2003-10-17 12:30:30 at UTC-7 is JD 2452930.312847.
  EXPECT_NEAR(julian_day({2003, 10, 17, 12, 30, 30, -7}), 2452930.312847, 1e-6);
}

TEST(SolarPosition, ValidDates) {
  EXPECT_TRUE(valid_date(2024, 2, 29));
  EXPECT_FALSE(valid_date(2023, 2, 29));
  EXPECT_FALSE(valid_date(1900, 2, 29));
  EXPECT_TRUE(valid_date(2000, 2, 29));
  EXPECT_FALSE(valid_date(2000, 4, 31));
  EXPECT_FALSE(valid_date(2000, 13, 1));
  EXPECT_FALSE(valid_date(2000, 1, 0));
}

TEST(SolarPosition, MeeusExample25a) {
  // Meeus example 25.a, 1992 October 13.0: apparent longitude 199.90895°, apparent declination
  // -7.78507° (the low-accuracy method the NOAA algorithm uses, so the same numbers to 1e-4°).
  SolarCoordinates c = solar_coordinates(2448908.5);
  EXPECT_NEAR(c.apparent_longitude_deg, 199.90895, 2e-4);
  EXPECT_NEAR(c.declination_deg, -7.78507, 2e-4);
  // Example 28.b gives the equation of time of that day as 13m 42.7s (eq. 28.3).
  EXPECT_NEAR(c.equation_of_time_min, 13.0 + 42.7 / 60.0, 0.02);
}

TEST(SolarPosition, NrelSpaExample) {
  // Reda & Andreas 2008, table A5.1 (lat 39.742476, lon -105.1786, 2003-10-17 12:30:30 UTC-7):
  // topocentric zenith 50.11162°, azimuth 194.34024°. The NOAA algorithm leaves out parallax
  // (0.0017° here) and refracts for a standard atmosphere instead of 820 hPa and 11 °C (0.004°), so
  // it should agree within 0.05° (its stated accuracy with these simplifications is ~0.01°).
  SunAngles s = solar_position(39.742476, -105.1786, {2003, 10, 17, 12, 30, 30, -7});
  EXPECT_NEAR(s.zenith_deg, 50.11162, 0.05);
  EXPECT_NEAR(s.azimuth_deg, 194.34024, 0.05);
  EXPECT_NEAR(s.elevation_deg + s.zenith_deg, 90.0, 1e-12);
  std::printf("NREL SPA example: zenith %.5f (error %+.5f), azimuth %.5f (error %+.5f)\n", s.zenith_deg,
              s.zenith_deg - 50.11162, s.azimuth_deg, s.azimuth_deg - 194.34024);
}

TEST(SolarPosition, GeometryOfNoonAndHemispheres) {
  // At the March equinox of 2024 (March 20, 03:06 UT) the sun is over the equator: at local solar
  // noon on the equator it is near the zenith, and in the northern mid-latitudes it is due south
  // at 90 - latitude.
  SolarCoordinates c = solar_coordinates(julian_day({2024, 3, 20, 3, 6, 0, 0}));
  EXPECT_NEAR(c.declination_deg, 0.0, 0.01);
  // Solar noon at Greenwich that day: 12:00 UT minus the equation of time.
  const double noon_min = 720.0 - c.equation_of_time_min;
  SolarTime t{2024, 3, 20, int(noon_min / 60), int(std::fmod(noon_min, 60.0)), std::fmod(noon_min * 60.0, 60.0), 0};
  SunAngles n = solar_position(45.0, 0.0, t);
  EXPECT_NEAR(n.azimuth_deg, 180.0, 0.1);
  EXPECT_NEAR(n.elevation_deg, 45.0 + refraction_deg(45.0), 0.15);
  SunAngles south = solar_position(-45.0, 0.0, t);  // southern hemisphere: due north
  EXPECT_TRUE(south.azimuth_deg < 0.1 || south.azimuth_deg > 359.9) << south.azimuth_deg;
  // Mornings have the sun in the east, afternoons in the west.
  SunAngles morning = solar_position(45.0, 0.0, {2024, 6, 21, 8, 0, 0, 0});
  SunAngles evening = solar_position(45.0, 0.0, {2024, 6, 21, 16, 0, 0, 0});
  EXPECT_GT(morning.azimuth_deg, 45.0);
  EXPECT_LT(morning.azimuth_deg, 135.0);
  EXPECT_GT(evening.azimuth_deg, 225.0);
  EXPECT_LT(evening.azimuth_deg, 315.0);
  // The UTC offset only relabels the clock: 14:00 at UTC+2 is 12:00 UTC.
  SunAngles a = solar_position(30.0, 20.0, {2024, 6, 21, 14, 0, 0, 2});
  SunAngles b = solar_position(30.0, 20.0, {2024, 6, 21, 12, 0, 0, 0});
  EXPECT_NEAR(a.azimuth_deg, b.azimuth_deg, 1e-9);
  EXPECT_NEAR(a.elevation_deg, b.elevation_deg, 1e-9);
}

TEST(SolarPosition, Refraction) {
  // Half a degree at the horizon (Bennett: 34' at 0°), a minute of arc at 45°, nothing overhead.
  EXPECT_NEAR(refraction_deg(0.0), 1735.0 / 3600.0, 1e-12);
  EXPECT_NEAR(refraction_deg(45.0) * 60.0, 0.97, 0.02);
  EXPECT_EQ(refraction_deg(89.0), 0.0);
}

TEST(Sky, ColourMatchingFunctions) {
  // The integrals of the CIE 1931 functions are 106.865 nm (x̄), 106.857 nm (ȳ) and 106.892 nm
  // (z̄); ȳ peaks at 1 near 555 nm. The fit's own error is a percent or so.
  glm::dvec3 sum(0.0);
  for (int l = 360; l <= 830; ++l) sum += glm::dvec3(cie_xyz_bar(l));
  EXPECT_NEAR(sum.x, 106.865, 1.5);
  EXPECT_NEAR(sum.y, 106.857, 1.5);
  EXPECT_NEAR(sum.z, 106.892, 1.5);
  EXPECT_NEAR(cie_xyz_bar(555).y, 1.0, 0.02);
}

TEST(Sky, ColourConversions) {
  // D65's chromaticity (0.3127, 0.3290) is white in Rec.709: R = G = B = Y.
  Color w = xyY_to_rec709(0.3127, 0.3290, 2.0);
  EXPECT_NEAR(w.r, 2.0, 2e-3);
  EXPECT_NEAR(w.g, 2.0, 2e-3);
  EXPECT_NEAR(w.b, 2.0, 2e-3);
  // The Y row of the inverse matrix is the luminance nytr uses.
  Color c = xyz_to_rec709(0.3, 0.5, 0.2);
  EXPECT_NEAR(luminance(c), 0.5, 1e-4);
  EXPECT_EQ(xyY_to_rec709(0.3, 0.0, 1.0), Color(0.f));
}

TEST(Sky, PlanckAndTheSolarConstant) {
  // Wien: a 5778 K black body peaks at 2.8977719e6 nm K / 5778 K = 501.5 nm.
  double best = 0, arg = 0;
  for (double l = 400; l < 600; l += 0.5)
    if (planck_radiance(l, 5778) > best) best = planck_radiance(l, 5778), arg = l;
  EXPECT_NEAR(arg, 501.5, 0.5);
  // Stefan-Boltzmann: ∫ B dλ = σ T⁴ / π.
  double total = 0;
  for (double l = 50; l < 100000; l += 0.5) total += planck_radiance(l, 5778) * 0.5;
  EXPECT_NEAR(total / (5.670374419e-8 * std::pow(5778.0, 4) / 3.14159265358979), 1.0, 1e-3);
  // Above the atmosphere the 0.53° disk gives the solar illuminance constant, 128 klux
  // (Darula, Kittler & Gueymard 2005: 128–133 klux by source); a black body's visible spectrum
  // differs from the sun's by a few percent.
  const double omega = 3.14159265358979 * std::pow(std::sin(0.5 * kSunAngularDiameterDeg * kDeg), 2);
  const double lux = luminance(sun_radiance(0, 2, true)) * 683.0 * omega;
  EXPECT_GT(lux, 120e3);
  EXPECT_LT(lux, 140e3);
}

TEST(Sky, SunThroughTheAtmosphere) {
  EXPECT_NEAR(air_mass(0.0), 1.0, 3e-3);
  EXPECT_NEAR(air_mass(60.0), 2.0, 0.01);
  EXPECT_GT(air_mass(90.0), 30.0);  // Kasten: about 36 at the horizon
  EXPECT_LT(air_mass(90.0), 40.0);
  const Color top = sun_radiance(0, 3, true), high = sun_radiance(90, 3), low = sun_radiance(5, 3);
  // Direct normal illuminance at sea level under a clear sky with the sun overhead is about
  // 100 klux (for T = 3 the transmittance at 550 nm is exp(-(0.100 + 0.20)) = 0.74).
  const double omega = 3.14159265358979 * std::pow(std::sin(0.5 * kSunAngularDiameterDeg * kDeg), 2);
  EXPECT_NEAR(
      luminance(high) / luminance(top),
      std::exp(-(0.008735 * std::pow(0.55, -4.08) + (0.04608365822050 * 3 - 0.04586025928522) * std::pow(0.55, -1.3))),
      0.03);
  EXPECT_GT(luminance(high) * 683 * omega, 80e3);
  EXPECT_LT(luminance(high) * 683 * omega, 110e3);
  // Low suns are dimmer and redder; hazier skies dimmer.
  EXPECT_LT(luminance(low), 0.5f * luminance(high));
  EXPECT_GT(low.r / low.b, 1.5f * high.r / high.b);
  EXPECT_LT(luminance(sun_radiance(45, 8)), luminance(sun_radiance(45, 2)));
}

TEST(Sky, PreethamZenithAndDistribution) {
  // Zenith luminance, appendix A.2, T = 3, θs = 30°: χ = (4/9 − 3/120)(π − π/3),
  // Yz = (4.0453·3 − 4.9710) tan χ − 0.2155·3 + 2.4192 kcd/m².
  const double ts = 30 * kDeg;
  PreethamSky sky(3.0, ts);
  const double chi = (4.0 / 9.0 - 3.0 / 120.0) * (3.14159265358979 - 2 * ts);
  EXPECT_NEAR(sky.zenith_luminance(), 1000 * ((4.0453 * 3 - 4.9710) * std::tan(chi) - 0.2155 * 3 + 2.4192), 1e-9);
  EXPECT_NEAR(sky.zenith_luminance(), 10390, 30);  // worked by hand: 10.39 kcd/m²
  // The zenith direction (θ = 0, γ = θs) has the zenith values by construction (eq. 3).
  Vec3 z = sky.xyY(0.0, ts);
  EXPECT_NEAR(z.z, sky.zenith_luminance(), 1e-3 * sky.zenith_luminance());
  EXPECT_NEAR(z.x, sky.zenith_x(), 1e-6);
  EXPECT_NEAR(z.y, sky.zenith_y(), 1e-6);
  // Clear skies are blue at the zenith: x, y below D65's.
  EXPECT_LT(z.x, 0.3127);
  EXPECT_LT(z.y, 0.3290);
  Color zc = sky.radiance(0.0, ts);
  EXPECT_GT(zc.b, zc.r);
  EXPECT_NEAR(luminance(zc) * 683.0, z.z, 1e-3 * z.z);
  // Brighter round the sun than opposite it, and towards the horizon than at the zenith away from it.
  EXPECT_GT(sky.xyY(ts + 5 * kDeg, 5 * kDeg).z, 2.f * sky.xyY(ts, 90 * kDeg).z);
  EXPECT_GT(sky.xyY(85 * kDeg, 150 * kDeg).z, sky.xyY(5 * kDeg, 150 * kDeg).z);
  // Hazier skies are whiter at the zenith.
  PreethamSky hazy(8.0, ts);
  EXPECT_GT(hazy.zenith_x(), sky.zenith_x());
}

TEST(Sky, FrameFollowsUpAndNorth) {
  // z-up terrain (x east, y north): the sky frame's +Y is +Z, −Z is north (+Y), +X east (+X).
  Mat4 m = sky_to_world(Vec3(0, 0, 1), Vec3(0, 1, 0));
  auto apply = [&](Vec3 v) { return Vec3(m * Vec4(v, 0.f)); };
  EXPECT_NEAR(glm::distance(apply(Vec3(0, 1, 0)), Vec3(0, 0, 1)), 0.f, 1e-6f);
  EXPECT_NEAR(glm::distance(apply(Vec3(0, 0, -1)), Vec3(0, 1, 0)), 0.f, 1e-6f);
  EXPECT_NEAR(glm::distance(apply(Vec3(1, 0, 0)), Vec3(1, 0, 0)), 0.f, 1e-6f);
  EXPECT_NEAR(glm::determinant(glm::mat3(m)), 1.f, 1e-6f);
  // +Y up with north −Z is the identity; a north not perpendicular to up is projected.
  EXPECT_EQ(sky_to_world(Vec3(0, 1, 0), Vec3(0, 0, -1)), Mat4(1.f));
  EXPECT_NEAR(glm::distance(Vec3(sky_to_world(Vec3(0, 2, 0), Vec3(0, 1, -3)) * Vec4(0, 0, -1, 0)), Vec3(0, 0, -1)), 0.f,
              1e-6f);
  // Azimuth 90 (east) at elevation 0 is +X; azimuth 0 at elevation 0 is north (−Z); 90° up is +Y.
  EXPECT_NEAR(glm::distance(sky_direction(90, 0), Vec3(1, 0, 0)), 0.f, 1e-6f);
  EXPECT_NEAR(glm::distance(sky_direction(0, 0), Vec3(0, 0, -1)), 0.f, 1e-6f);
  EXPECT_NEAR(glm::distance(sky_direction(123, 90), Vec3(0, 1, 0)), 0.f, 1e-6f);
}

TEST(Sky, TabulatedMapAndGround) {
  SkySettings s;
  s.turbidity = 3;
  s.sun_azimuth_deg = 135;  // south-east
  s.sun_elevation_deg = 30;
  s.width = 256;
  Sky sky = make_sky(s);
  ASSERT_EQ(sky.map->width, 256);
  ASSERT_EQ(sky.map->height, 128);
  PreethamSky model(3, 60 * kDeg);
  // A texel centre holds the model's radiance for its direction.
  for (Vec2 uv : {Vec2(0.3f, 0.2f), Vec2(0.71f, 0.45f), Vec2(0.05f, 0.01f)}) {
    int i = int(uv.x * 256), j = int(uv.y * 128);
    Vec3 d = sampling::latlong_to_direction(Vec2((i + 0.5f) / 256.f, (j + 0.5f) / 128.f));
    Color expect = model.radiance(std::acos(d.y), std::acos(glm::dot(d, sky.sun_direction)));
    const float* p = &sky.map->rgb[size_t(j * 256 + i) * 3];
    EXPECT_NEAR(p[0], expect.r, 1e-5f * expect.r);
    EXPECT_NEAR(p[2], expect.b, 1e-5f * expect.b);
  }
  // The brightest texel of the map is next to the sun.
  size_t best = 0;
  for (size_t k = 0; k < sky.map->rgb.size() / 3; ++k)
    if (luminance(Color(sky.map->rgb[3 * k], sky.map->rgb[3 * k + 1], sky.map->rgb[3 * k + 2])) >
        luminance(Color(sky.map->rgb[3 * best], sky.map->rgb[3 * best + 1], sky.map->rgb[3 * best + 2])))
      best = k;
  Vec3 brightest =
      sampling::latlong_to_direction(Vec2((float(best % 256) + 0.5f) / 256.f, (float(best / 256) + 0.5f) / 128.f));
  EXPECT_GT(glm::dot(brightest, sky.sun_direction), std::cos(4 * kDeg));
  // The horizontal irradiance of the tabulated sky against a fine quadrature of the model itself.
  double E = 0;
  const int n = 2000;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n / 4; ++b) {
      const double theta = (b + 0.5) / (n / 4) * 0.5 * 3.14159265358979, phi = (a + 0.5) / n * 2 * 3.14159265358979;
      Vec3 d(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)), float(std::sin(theta) * std::sin(phi)));
      E += luminance(model.radiance(theta, std::acos(std::clamp(double(glm::dot(d, sky.sun_direction)), -1.0, 1.0)))) *
           std::cos(theta) * std::sin(theta) * (0.5 * 3.14159265358979 / (n / 4)) * (2 * 3.14159265358979 / n);
    }
  EXPECT_NEAR(luminance(sky.sky_irradiance), E, 0.01 * E);
  // Diffuse horizontal illuminance of a clear sky with the sun at 30°: of the order of 10–20 klux.
  EXPECT_GT(E * 683, 5e3);
  EXPECT_LT(E * 683, 30e3);
  // Black ground by default; with an albedo, albedo × (sky + sun horizontal irradiance) / π.
  EXPECT_EQ(sky.ground_radiance, Color(0.f));
  EXPECT_EQ(sky.map->rgb.back(), 0.f);
  s.ground_albedo = Color(0.2f);
  Sky lit = make_sky(s);
  const Color Eg = lit.sky_irradiance + lit.sun_irradiance * 0.5f;
  EXPECT_NEAR(lit.ground_radiance.g, 0.2f * Eg.g / kPi, 1e-5f * Eg.g);
  EXPECT_EQ(lit.map->rgb.back(), lit.ground_radiance.b);
  // Sun disk: E = L π sin²(0.265°).
  EXPECT_NEAR(lit.sun_irradiance.g, lit.sun_radiance.g * kPi * std::pow(std::sin(0.265 * kDeg), 2),
              1e-3f * lit.sun_irradiance.g);
}

TEST(Sky, EnvironmentLightInAZUpWorld) {
  // The tabulated map through the existing environment light with the sky frame of a z-up scene:
  // the world direction towards the sun's azimuth is the bright side.
  SkySettings s;
  s.sun_azimuth_deg = 90;  // east = world +X
  s.sun_elevation_deg = 20;
  s.width = 128;
  Sky sky = make_sky(s);
  EnvironmentMap env(sky.map, Color(1.f), sky_to_world(Vec3(0, 0, 1), Vec3(0, 1, 0)));
  const Vec3 east_low(std::cos(25 * kDeg), 0, std::sin(25 * kDeg)),
      west_low(-std::cos(25 * kDeg), 0, std::sin(25 * kDeg));
  EXPECT_GT(luminance(env.eval(east_low)), 2.f * luminance(env.eval(west_low)));
  EXPECT_EQ(env.eval(Vec3(0, 0, -1)), Color(0.f));  // below the horizon: black ground
  EXPECT_GT(luminance(env.eval(Vec3(0, 0, 1))), 0.f);
}

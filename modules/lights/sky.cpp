#include "lights/sky.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "imageio/image.h"
#include "pbs/material.h"
#include "sampling/spherical.h"

namespace nytr::lights {
namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr double kDeg = kPiD / 180.0;

// One lobe of the Wyman et al. 2013 fit: a Gaussian with different widths left and right of mu.
double lobe(double x, double mu, double s_left, double s_right) {
  const double t = (x - mu) / (x < mu ? s_left : s_right);
  return std::exp(-0.5 * t * t);
}

}  // namespace

Color xyz_to_rec709(double X, double Y, double Z) {
  return Color(float(3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z),
               float(-0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z),
               float(0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z));
}

Color xyY_to_rec709(double x, double y, double Y) {
  if (!(y > 0)) return Color(0.f);
  return xyz_to_rec709(x * Y / y, Y, (1 - x - y) * Y / y);
}

Vec3 cie_xyz_bar(double l) {
  const double x =
      1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2);
  const double y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
  const double z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
  return Vec3(float(x), float(y), float(z));
}

double planck_radiance(double lambda_nm, double kelvin) {
  const double c1 = 1.191042972e-16;  // 2 h c², W m² / sr
  const double c2 = 1.438776877e-2;   // h c / k, m K
  const double l = lambda_nm * 1e-9;
  return c1 / (l * l * l * l * l) / std::expm1(c2 / (l * kelvin)) * 1e-9;
}

double air_mass(double zenith_deg) {
  return 1.0 / (std::cos(zenith_deg * kDeg) + 0.15 * std::pow(93.885 - zenith_deg, -1.253));
}

Color sun_radiance(double elevation_deg, double turbidity, bool above_atmosphere) {
  const double m = above_atmosphere ? 0.0 : air_mass(90.0 - elevation_deg);
  const double beta = 0.04608365822050 * turbidity - 0.04586025928522;  // Angstrom's turbidity coefficient
  double X = 0, Y = 0, Z = 0;
  for (int l = 380; l <= 780; ++l) {
    const double um = l * 1e-3;
    const double tau = std::exp(-m * (0.008735 * std::pow(um, -4.08) + beta * std::pow(um, -1.3)));
    const double L = planck_radiance(l, 5778.0) * tau;
    const Vec3 bar = cie_xyz_bar(l);
    X += L * bar.x;
    Y += L * bar.y;
    Z += L * bar.z;
  }
  return glm::max(xyz_to_rec709(X, Y, Z), Color(0.f));
}

PreethamSky::PreethamSky(double T, double theta_s) {
  // Perez coefficients as linear functions of turbidity (appendix A.2).
  const double Y[5] = {0.1787 * T - 1.4630, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251, 0.1206 * T - 2.5771,
                       -0.0670 * T + 0.3703};
  const double x[5] = {-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125, -0.0641 * T - 0.8989,
                       -0.0033 * T + 0.0452};
  const double y[5] = {-0.0167 * T - 0.2608, -0.0950 * T + 0.0092, -0.0079 * T + 0.2102, -0.0441 * T - 1.6537,
                       -0.0109 * T + 0.0529};
  std::copy(Y, Y + 5, cY_);
  std::copy(x, x + 5, cx_);
  std::copy(y, y + 5, cy_);
  // Zenith luminance (kcd/m²) and chromaticity (appendix A.2).
  const double chi = (4.0 / 9.0 - T / 120.0) * (kPiD - 2.0 * theta_s);
  Yz_ = ((4.0453 * T - 4.9710) * std::tan(chi) - 0.2155 * T + 2.4192) * 1000.0;
  const double t1 = theta_s, t2 = t1 * t1, t3 = t2 * t1, T2 = T * T;
  xz_ = T2 * (0.00166 * t3 - 0.00375 * t2 + 0.00209 * t1) +
        T * (-0.02903 * t3 + 0.06377 * t2 - 0.03202 * t1 + 0.00394) +
        (0.11693 * t3 - 0.21196 * t2 + 0.06052 * t1 + 0.25886);
  yz_ = T2 * (0.00275 * t3 - 0.00610 * t2 + 0.00317 * t1) +
        T * (-0.04214 * t3 + 0.08970 * t2 - 0.04153 * t1 + 0.00516) +
        (0.15346 * t3 - 0.26756 * t2 + 0.06670 * t1 + 0.26688);
  denY_ = perez(cY_, 0.0, theta_s);
  denx_ = perez(cx_, 0.0, theta_s);
  deny_ = perez(cy_, 0.0, theta_s);
}

// Perez et al. 1993: F(θ, γ) = (1 + A e^{B / cos θ}) (1 + C e^{D γ} + E cos² γ).
double PreethamSky::perez(const double* c, double theta, double gamma) const {
  const double cos_t = std::max(std::cos(theta), 1e-6);
  const double cos_g = std::cos(gamma);
  return (1.0 + c[0] * std::exp(c[1] / cos_t)) * (1.0 + c[2] * std::exp(c[3] * gamma) + c[4] * cos_g * cos_g);
}

Vec3 PreethamSky::xyY(double theta, double gamma) const {
  return Vec3(float(xz_ * perez(cx_, theta, gamma) / denx_), float(yz_ * perez(cy_, theta, gamma) / deny_),
              float(Yz_ * perez(cY_, theta, gamma) / denY_));
}

Color PreethamSky::radiance(double theta, double gamma) const {
  Vec3 c = xyY(theta, gamma);
  return glm::max(xyY_to_rec709(c.x, c.y, double(c.z) / 683.0), Color(0.f));
}

Mat4 sky_to_world(const Vec3& up_in, const Vec3& north_in) {
  NYTR_CHECK(glm::length(up_in) > 0.f);
  const Vec3 up = glm::normalize(up_in);
  Vec3 north = north_in - up * glm::dot(north_in, up);
  NYTR_CHECK(glm::length(north) > 1e-6f * glm::length(north_in));
  north = glm::normalize(north);
  const Vec3 east = glm::cross(north, up);
  Mat4 m(1.f);
  m[0] = Vec4(east, 0.f);
  m[1] = Vec4(up, 0.f);
  m[2] = Vec4(-north, 0.f);
  return m;
}

Vec3 sky_direction(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * kDeg, e = elevation_deg * kDeg;
  return glm::normalize(Vec3(float(std::cos(e) * std::sin(a)), float(std::sin(e)), float(-std::cos(e) * std::cos(a))));
}

Sky make_sky(const SkySettings& s) {
  NYTR_CHECK(s.width >= 4 && s.width % 2 == 0);
  NYTR_CHECK(s.sun_elevation_deg >= 0.0 && s.sun_elevation_deg <= 90.0);
  Sky sky;
  sky.sun_direction = sky_direction(s.sun_azimuth_deg, s.sun_elevation_deg);
  const double sun_theta = (90.0 - s.sun_elevation_deg) * kDeg;
  PreethamSky model(s.turbidity, sun_theta);
  sky.sun_radiance = sun_radiance(s.sun_elevation_deg, s.turbidity);
  const double cos_max = std::cos(0.5 * kSunAngularDiameterDeg * kDeg);
  // A uniform disk of radiance L gives E = L π sin²θmax at normal incidence.
  sky.sun_irradiance = sky.sun_radiance * float(kPiD * (1.0 - cos_max * cos_max));

  auto img = std::make_shared<imageio::Image>();
  const int w = s.width, h = s.width / 2;
  img->width = w;
  img->height = h;
  img->path = "<preetham sky>";
  img->rgb.assign(size_t(w) * size_t(h) * 3, 0.f);
  glm::dvec3 E(0.0);
  const double d_omega_uv = (2.0 * kPiD / w) * (kPiD / h);
  for (int j = 0; j < h; ++j) {
    const double v = (j + 0.5) / h;
    for (int i = 0; i < w; ++i) {
      const Vec3 d = sampling::latlong_to_direction(Vec2(float((i + 0.5) / w), float(v)));
      if (!(d.y > 0.f)) continue;
      const double gamma = std::acos(std::clamp(double(glm::dot(d, sky.sun_direction)), -1.0, 1.0));
      const Color L = model.radiance(std::acos(double(d.y)), gamma);
      float* p = &img->rgb[(size_t(j) * size_t(w) + size_t(i)) * 3];
      p[0] = L.r;
      p[1] = L.g;
      p[2] = L.b;
      E += glm::dvec3(L) * double(d.y) * d_omega_uv * std::sin(v * kPiD);
    }
  }
  sky.sky_irradiance = Color(E);
  const Color E_ground =
      sky.sky_irradiance + sky.sun_irradiance * float(s.sun_scale * std::sin(s.sun_elevation_deg * kDeg));
  sky.ground_radiance = s.ground_albedo * E_ground * float(1.0 / kPiD);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Vec3 d = sampling::latlong_to_direction(Vec2(float((i + 0.5) / w), float((j + 0.5) / h)));
      if (d.y > 0.f) continue;
      float* p = &img->rgb[(size_t(j) * size_t(w) + size_t(i)) * 3];
      p[0] = sky.ground_radiance.r;
      p[1] = sky.ground_radiance.g;
      p[2] = sky.ground_radiance.b;
    }
  sky.map = std::move(img);
  return sky;
}

}  // namespace nytr::lights

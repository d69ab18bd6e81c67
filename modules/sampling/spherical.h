// sampling/spherical.h — spherical coordinates in the local frame and the latitude-longitude
// (equirectangular) convention of environment maps.
//
// Local shading frame (z up, core/math.h Frame):
//   w = (sin(theta) cos(phi), sin(theta) sin(phi), cos(theta)), theta in [0, pi], phi in [0, 2 pi).
//
// Lat-long environment maps, in WORLD space with +Y up (the nytr convention):
//   theta = acos(w.y)            angle from +Y: 0 at the zenith, pi at the nadir
//   phi   = atan2(-w.x, w.z)     in [0, 2 pi), 0 at +Z, turning towards -X, then -Z, then +X
//   u = phi / (2 pi)             column, left (0) to right (1)
//   v = theta / pi               row, top (0, the sky) to bottom (1)
//   w(u, v) = (-sin(theta) sin(phi), cos(theta), sin(theta) cos(phi))
// So the image centre (u, v) = (0.5, 0.5) is the horizon direction -Z (what a default camera looking
// down -Z sees), u = 0.75 is +X (to its right), u = 0.25 is -X, and the left and right edges are +Z
// (behind). Texel (i, j) of a W x H image covers u in [i/W, (i+1)/W), v in [j/H, (j+1)/H); j = 0 is
// the top row of the image file.
//
// Jacobian: d(omega) = sin(theta) d(theta) d(phi) = 2 pi^2 sin(theta) du dv, so a density p_uv over
// the map is p_uv / (2 pi^2 sin(theta)) per unit solid angle. To importance-sample a map, weight
// each texel by its luminance times sin(theta at its row centre) before building Distribution2D.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/math.h"

namespace nytr::sampling {

// ---- local frame (z up) ------------------------------------------------------------------------

inline Vec3 spherical_direction(float sin_theta, float cos_theta, float phi) {
  return Vec3(std::clamp(sin_theta, -1.f, 1.f) * std::cos(phi), std::clamp(sin_theta, -1.f, 1.f) * std::sin(phi),
              std::clamp(cos_theta, -1.f, 1.f));
}
inline float spherical_theta(const Vec3& w) { return std::acos(std::clamp(w.z, -1.f, 1.f)); }
inline float spherical_phi(const Vec3& w) {
  float p = std::atan2(w.y, w.x);
  return p < 0.f ? p + 2.f * kPi : p;
}

// ---- lat-long maps (world, +Y up) --------------------------------------------------------------

// theta in [0, pi], phi in [0, 2 pi) of the convention above.
inline Vec3 latlong_direction(float theta, float phi) {
  float s = std::sin(theta);
  return Vec3(-s * std::sin(phi), std::cos(theta), s * std::cos(phi));
}
inline float latlong_theta(const Vec3& w) { return std::acos(std::clamp(w.y, -1.f, 1.f)); }
inline float latlong_phi(const Vec3& w) {
  float p = std::atan2(-w.x, w.z);
  return p < 0.f ? p + 2.f * kPi : p;
}

// (u, v) in [0,1]^2 -> unit direction.
inline Vec3 latlong_to_direction(Vec2 uv) { return latlong_direction(uv.y * kPi, uv.x * 2.f * kPi); }
// Unit direction -> (u, v) in [0, 1)^2 (clamped below 1 so it indexes a texel).
inline Vec2 direction_to_latlong(const Vec3& w) {
  return Vec2(std::min(latlong_phi(w) * kInv2Pi, kOneMinusEpsilon),
              std::min(latlong_theta(w) * kInvPi, kOneMinusEpsilon));
}

// d(omega) / (du dv) at map row v.
inline float latlong_jacobian(float v) { return 2.f * kPi * kPi * std::sin(v * kPi); }
// A density per unit (u, v) area to one per unit solid angle; 0 at the poles, where the map
// degenerates (sample there with zero probability).
inline float latlong_pdf_to_solid_angle(float pdf_uv, float sin_theta) {
  return sin_theta > 0.f ? pdf_uv / (2.f * kPi * kPi * sin_theta) : 0.f;
}

}  // namespace nytr::sampling

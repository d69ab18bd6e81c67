// sampling/warps.h — maps from the unit square [0,1)^2 to the domains a renderer samples, with
// their densities and, where they exist, their inverses (for round-trip tests, MIS bookkeeping and
// sample-space manipulation).
//
// Conventions: directions are in the local shading frame, z up (core/math.h Frame); densities are
// per unit solid angle for directions and per unit area for disk and triangle points. Every pdf
// returns 0 outside the warp's support. Inverses take points of the support and return a point of
// [0,1]^2 (at the seams, e.g. phi = 0, either edge of the square may come back).
#pragma once

#include <algorithm>
#include <cmath>

#include "core/math.h"

namespace nytr::sampling {

// ---- disk --------------------------------------------------------------------------------------

// Shirley & Chiu 1997, "A low distortion map between disk and square": concentric squares to
// concentric circles, area preserving up to the constant pi/4. Unit disk, pdf 1/pi.
namespace detail {
// cos and sin of t in [-pi/4, pi/4] by their Taylor series to degree 8 / 9: the first omitted terms,
// t^10/10! and t^11/11!, are below 2.6e-8 and 1.8e-9 there (under half a float ulp of the results),
// and no libm call (this is on the BSDF-sampling hot path). Evaluated in t^2 by Estrin's scheme
// (pairs of terms combined with t^4), not Horner's: half the chain of dependent multiply-adds.
inline Vec2 cos_sin_quarter(float t) {
  float t2 = t * t, t4 = t2 * t2;
  float c01 = 1.f - 0.5f * t2, c23 = 1.f / 24 - (1.f / 720) * t2;
  float c = c01 + t4 * (c23 + t4 * (1.f / 40320));
  float s01 = 1.f - (1.f / 6) * t2, s23 = 1.f / 120 - (1.f / 5040) * t2;
  float s = t * (s01 + t4 * (s23 + t4 * (1.f / 362880)));
  return Vec2(c, s);
}
}  // namespace detail

inline Vec2 square_to_concentric_disk(Vec2 u) {
  float ox = 2.f * u.x - 1.f, oy = 2.f * u.y - 1.f;
  if (ox == 0.f && oy == 0.f) return Vec2(0.f);
  // theta = (pi/4)(oy/ox) when |ox| > |oy|, else pi/2 - (pi/4)(ox/oy) (cos and sin swap). Written
  // with selects, not branches: which case applies is a coin flip for random input.
  bool x_major = std::abs(ox) > std::abs(oy);
  float r = x_major ? ox : oy;
  float num = x_major ? oy : ox;
  Vec2 cs = detail::cos_sin_quarter((kPi / 4.f) * (num / r));
  return r * (x_major ? cs : Vec2(cs.y, cs.x));
}
inline float concentric_disk_pdf(Vec2 p) { return glm::dot(p, p) <= 1.f ? kInvPi : 0.f; }
inline Vec2 concentric_disk_to_square(Vec2 p) {
  float r = std::sqrt(p.x * p.x + p.y * p.y);
  float ox, oy;
  if (r == 0.f) return Vec2(0.5f);
  if (std::abs(p.x) >= std::abs(p.y)) {
    // theta = atan(y/x) in [-pi/4, pi/4], and the signed radius carries the half-plane.
    ox = std::copysign(r, p.x);
    oy = ox * std::atan(p.y / p.x) * (4.f / kPi);
  } else {
    oy = std::copysign(r, p.y);
    ox = oy * std::atan(p.x / p.y) * (4.f / kPi);
  }
  return Vec2(std::clamp(0.5f * (ox + 1.f), 0.f, 1.f), std::clamp(0.5f * (oy + 1.f), 0.f, 1.f));
}

// ---- sphere and hemisphere ---------------------------------------------------------------------

inline Vec3 square_to_uniform_sphere(Vec2 u) {
  float z = 1.f - 2.f * u.x;
  float r = safe_sqrt(1.f - z * z);
  float phi = 2.f * kPi * u.y;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}
inline float uniform_sphere_pdf() { return kInv4Pi; }
inline Vec2 uniform_sphere_to_square(const Vec3& w) {
  float phi = std::atan2(w.y, w.x);
  if (phi < 0.f) phi += 2.f * kPi;
  return Vec2(std::clamp(0.5f * (1.f - w.z), 0.f, 1.f), std::min(phi * kInv2Pi, 1.f));
}

// z >= 0.
inline Vec3 square_to_uniform_hemisphere(Vec2 u) {
  float z = u.x;
  float r = safe_sqrt(1.f - z * z);
  float phi = 2.f * kPi * u.y;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}
inline float uniform_hemisphere_pdf(const Vec3& w) { return w.z >= 0.f ? kInv2Pi : 0.f; }
inline Vec2 uniform_hemisphere_to_square(const Vec3& w) {
  float phi = std::atan2(w.y, w.x);
  if (phi < 0.f) phi += 2.f * kPi;
  return Vec2(std::clamp(w.z, 0.f, 1.f), std::min(phi * kInv2Pi, 1.f));
}

// Malley's method: project the concentric disk up to the hemisphere. pdf cos(theta)/pi.
// The disk point's radius is |r| of the concentric map, so z = sqrt(1 - r^2) is computed from r
// alongside the angle's polynomial rather than after it (the warp is a chain of dependent
// operations on the path's critical path).
inline Vec3 square_to_cosine_hemisphere(Vec2 u) {
  float ox = 2.f * u.x - 1.f, oy = 2.f * u.y - 1.f;
  if (ox == 0.f && oy == 0.f) return Vec3(0.f, 0.f, 1.f);
  bool x_major = std::abs(ox) > std::abs(oy);
  float r = x_major ? ox : oy;
  float num = x_major ? oy : ox;
  float z = safe_sqrt(1.f - r * r);
  Vec2 cs = detail::cos_sin_quarter((kPi / 4.f) * (num / r));
  Vec2 d = r * (x_major ? cs : Vec2(cs.y, cs.x));
  return Vec3(d.x, d.y, z);
}
inline float cosine_hemisphere_pdf(float cos_theta) { return cos_theta > 0.f ? cos_theta * kInvPi : 0.f; }
inline float cosine_hemisphere_pdf(const Vec3& w) { return cosine_hemisphere_pdf(w.z); }
inline Vec2 cosine_hemisphere_to_square(const Vec3& w) { return concentric_disk_to_square(Vec2(w.x, w.y)); }

// Density (n+1)/(2 pi) cos^n(theta) on z >= 0 (the normalised Phong lobe); n >= 0. cos(theta) is
// u.x^(1/(n+1)), the inverse of the cosine's marginal CDF.
inline Vec3 square_to_power_cosine_hemisphere(Vec2 u, float exponent) {
  float z = std::pow(u.x, 1.f / (exponent + 1.f));
  float r = safe_sqrt(1.f - z * z);
  float phi = 2.f * kPi * u.y;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}
inline float power_cosine_hemisphere_pdf(float cos_theta, float exponent) {
  return cos_theta > 0.f ? (exponent + 1.f) * kInv2Pi * std::pow(cos_theta, exponent) : 0.f;
}
inline float power_cosine_hemisphere_pdf(const Vec3& w, float exponent) {
  return power_cosine_hemisphere_pdf(w.z, exponent);
}
inline Vec2 power_cosine_hemisphere_to_square(const Vec3& w, float exponent) {
  float phi = std::atan2(w.y, w.x);
  if (phi < 0.f) phi += 2.f * kPi;
  return Vec2(std::clamp(std::pow(std::max(w.z, 0.f), exponent + 1.f), 0.f, 1.f), std::min(phi * kInv2Pi, 1.f));
}

// Uniform over the cone of directions with cos(theta) >= cos_max around +z (also: the spherical cap
// a sphere subtends, a sun disk). sin(theta) comes from 1 - cos(theta), exact for tiny cones.
inline Vec3 square_to_uniform_cone(Vec2 u, float cos_max) {
  float one_minus_cos = u.x * (1.f - cos_max);
  float z = 1.f - one_minus_cos;
  float r = safe_sqrt(one_minus_cos * (2.f - one_minus_cos));
  float phi = 2.f * kPi * u.y;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}
inline float uniform_cone_pdf(float cos_max) { return 1.f / (2.f * kPi * (1.f - cos_max)); }
inline float uniform_cone_pdf(const Vec3& w, float cos_max) { return w.z >= cos_max ? uniform_cone_pdf(cos_max) : 0.f; }
inline Vec2 uniform_cone_to_square(const Vec3& w, float cos_max) {
  float phi = std::atan2(w.y, w.x);
  if (phi < 0.f) phi += 2.f * kPi;
  // 1 - cos(theta) from sin^2 / (1 + cos) keeps precision near the axis.
  float sin2 = w.x * w.x + w.y * w.y;
  float one_minus_cos = w.z > 0.f ? sin2 / (1.f + w.z) : 1.f - w.z;
  return Vec2(std::clamp(one_minus_cos / (1.f - cos_max), 0.f, 1.f), std::min(phi * kInv2Pi, 1.f));
}
// The cap of the unit sphere above height cos_max: the same warp.
inline Vec3 square_to_uniform_sphere_cap(Vec2 u, float cos_max) { return square_to_uniform_cone(u, cos_max); }
inline float uniform_sphere_cap_pdf(const Vec3& w, float cos_max) { return uniform_cone_pdf(w, cos_max); }
inline Vec2 uniform_sphere_cap_to_square(const Vec3& w, float cos_max) { return uniform_cone_to_square(w, cos_max); }

// Clarberg 2008, "Fast equal-area mapping of the (hemi)sphere using SIMD": the square folded as an
// octahedron onto the sphere, area preserving (pdf 1/(4 pi)) and continuous, with low distortion.
// The inner diamond |2u-1|+|2v-1| <= 1 is the upper hemisphere.
inline Vec3 square_to_equal_area_sphere(Vec2 p) {
  float u = 2.f * p.x - 1.f, v = 2.f * p.y - 1.f;
  float up = std::abs(u), vp = std::abs(v);
  float signed_distance = 1.f - (up + vp);
  float r = 1.f - std::abs(signed_distance);
  float phi = (r == 0.f ? 1.f : (vp - up) / r + 1.f) * (kPi / 4.f);
  float z = std::copysign(1.f - r * r, signed_distance);
  float s = r * safe_sqrt(2.f - r * r);
  return Vec3(std::copysign(std::cos(phi), u) * s, std::copysign(std::sin(phi), v) * s, z);
}
inline float equal_area_sphere_pdf() { return kInv4Pi; }
inline Vec2 equal_area_sphere_to_square(const Vec3& w) {
  float ax = std::abs(w.x), ay = std::abs(w.y), az = std::abs(w.z);
  float r = safe_sqrt(1.f - az);
  float t = std::atan2(ay, ax) * (4.f / kPi) - 1.f;  // (|v| - |u|) / r
  float up, vp;
  if (w.z >= 0.f) {
    up = 0.5f * r * (1.f - t);
    vp = 0.5f * r * (1.f + t);
  } else {
    up = 0.5f * (2.f - r - t * r);
    vp = 0.5f * (2.f - r + t * r);
  }
  return Vec2(std::clamp(0.5f * (std::copysign(up, w.x) + 1.f), 0.f, 1.f),
              std::clamp(0.5f * (std::copysign(vp, w.y) + 1.f), 0.f, 1.f));
}

// ---- triangle ----------------------------------------------------------------------------------

// Heitz 2019, "A low-distortion map between triangle and square": barycentrics (b0, b1, b2) uniform
// over the triangle, area preserving (piecewise linear with Jacobian 1/2) and cheaper than the
// square-root map. Density 2 with respect to (b0, b1) on the half square b0 + b1 <= 1.
inline Vec3 square_to_uniform_triangle(Vec2 u) {
  float b0, b1;
  if (u.y > u.x) {
    b0 = 0.5f * u.x;
    b1 = u.y - b0;
  } else {
    b1 = 0.5f * u.y;
    b0 = u.x - b1;
  }
  return Vec3(b0, b1, 1.f - b0 - b1);
}
inline float uniform_triangle_pdf(Vec2 b01) { return b01.x >= 0.f && b01.y >= 0.f && b01.x + b01.y <= 1.f ? 2.f : 0.f; }
inline Vec2 uniform_triangle_to_square(const Vec3& b) {
  if (b.y > b.x) return Vec2(2.f * b.x, b.x + b.y);
  return Vec2(b.x + b.y, 2.f * b.y);
}

}  // namespace nytr::sampling

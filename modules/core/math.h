// core/math.h — vector types (GLM) and the small geometric helpers every module shares.
#pragma once

#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>

namespace nytr {

using Vec2 = glm::vec2;
using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using Mat4 = glm::mat4;
using IVec2 = glm::ivec2;
// Linear Rec.709 RGB (DESIGN.md §8).
using Color = glm::vec3;

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInv2Pi = 0.15915494309189533577f;
inline constexpr float kInv4Pi = 0.07957747154594766788f;
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();
inline constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;

inline float luminance(const Color& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }
inline float max_component(const Vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }
inline bool is_black(const Color& c) { return c.r == 0.f && c.g == 0.f && c.b == 0.f; }
inline bool is_finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline float safe_sqrt(float x) { return std::sqrt(std::max(0.f, x)); }
// `v` scaled to unit length, or false when it has no direction (zero or not finite). Divides by
// the largest component first, so neither the squares of huge components (1e30: the length
// overflows and v / length is 0) nor those of tiny ones (1e-25: the squares are denormal and the
// length is inexact) spoil the result.
inline bool normalize_direction(Vec3& v) {
  if (!is_finite(v)) return false;
  const float m = std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z)));
  if (!(m > 0.f)) return false;
  const Vec3 s = v / m;
  v = s / std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
  return true;
}
inline float sqr(float x) { return x * x; }

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an orthonormal basis,
// revisited"). The local frame has z along the normal.
struct Frame {
  Vec3 s, t, n;
  Frame() : s(1, 0, 0), t(0, 1, 0), n(0, 0, 1) {}
  explicit Frame(const Vec3& normal) : n(normal) {
    float sign = std::copysign(1.f, n.z);
    float a = -1.f / (sign + n.z);
    float b = n.x * n.y * a;
    s = Vec3(1.f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    t = Vec3(b, sign + n.y * n.y * a, -n.y);
  }
  // Frame with a given tangent direction (orthogonalised against n).
  Frame(const Vec3& normal, const Vec3& tangent) : n(normal) {
    Vec3 s0 = tangent - n * glm::dot(n, tangent);
    float l = glm::length(s0);
    if (!(l > 1e-6f)) {
      *this = Frame(normal);
      return;
    }
    s = s0 / l;
    t = glm::cross(n, s);
  }
  Vec3 to_local(const Vec3& v) const { return Vec3(glm::dot(v, s), glm::dot(v, t), glm::dot(v, n)); }
  Vec3 to_world(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
};

struct Bounds3 {
  Vec3 lo{kInfinity}, hi{-kInfinity};
  void extend(const Vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void extend(const Bounds3& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x; }
  Vec3 center() const { return (lo + hi) * 0.5f; }
  Vec3 extent() const { return hi - lo; }
};

}  // namespace nytr

// pbs/bsdf_contract.h — what every lobe shares: transport mode, lobe flags, the sample record and
// the classical view response. Lobes live in bsdf.h (the spine's four: Lambert, Phong, mirror,
// smooth dielectric) and lobes/: conductor.h (smooth conductor), microfacet.h (the two GGX lobes,
// rough conductor and rough dielectric) and lafortune.h; all work in the local shading frame
// (z = shading normal), f WITHOUT the cosine factor.
#pragma once

#include <cstdint>
#include <optional>

#include "core/math.h"

namespace nytr::pbs {

enum class TransportMode : uint8_t { radiance, importance };

// Lobe description used by integrators (DESIGN.md §2).
enum LobeFlags : uint8_t {
  kReflection = 1 << 0,
  kTransmission = 1 << 1,
  kDiffuse = 1 << 2,
  kGlossy = 1 << 3,
  kSpecular = 1 << 4,  // a Dirac delta: never evaluated, only sampled
  kAllLobes = 0xff,
};

inline float cos_theta(const Vec3& w) { return w.z; }
inline float abs_cos_theta(const Vec3& w) { return std::abs(w.z); }
inline bool same_hemisphere(const Vec3& a, const Vec3& b) { return a.z * b.z > 0.f; }
inline Vec3 reflect_z(const Vec3& wo) { return Vec3(-wo.x, -wo.y, wo.z); }

struct BSDFSample {
  Color weight{0.f};  // f * |cos θi| / pdf (for specular lobes: the lobe's throughput)
  Vec3 wi{0.f};
  float pdf = 0.f;    // solid-angle density; for specular lobes the discrete selection probability
  uint8_t flags = 0;  // flags of the sampled lobe
  float eta = 1.f;    // relative IOR crossed (1 for reflection)
  bool is_specular() const { return flags & kSpecular; }
};

// Classical description for the effector's Whitted renderer (view response, DESIGN.md §2 item 1).
struct ViewResponse {
  Color diffuse{0.f}, specular{0.f};
  float exponent = 1.f;
  Color reflection{0.f}, transmission{0.f};
  float ior = 1.f;
  // Weighted sum of the responses of several lobes (exponent and ior: of the strongest specular).
  void accumulate(const ViewResponse& v, const Color& w) {
    diffuse += w * v.diffuse;
    if (luminance(w * v.specular) > luminance(specular)) exponent = v.exponent;
    specular += w * v.specular;
    reflection += w * v.reflection;
    if (luminance(v.transmission) > 0.f) ior = v.ior;
    transmission += w * v.transmission;
  }
};

// Unpolarised Fresnel reflectance of a dielectric interface; cos_i on the side of the incident ray
// (negative: the ray comes from inside).
float fresnel_dielectric(float cos_i, float eta);
// Mirror reflection of w about the unit normal n.
inline Vec3 reflect(const Vec3& w, const Vec3& n) { return -w + 2.f * glm::dot(w, n) * n; }

}  // namespace nytr::pbs

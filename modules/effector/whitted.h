// effector/whitted.h — path A's classical ray tracer (Whitted 1980) over the physical renderer's
// World, filling the light breakdown (breakdown.h) at each point it shades and then running that
// material's effect nodes.
//
// What it computes (README.md, "Path A"), for the view response (diffuse reflectance kd, Phong
// specular ks and exponent n, mirror reflectance, transmission and IOR) of a light-integration node:
//   * direct light from point, spot and directional lights (directional lights of any angular size
//     as a delta light along their axis) and from every emissive triangle as a point light at its
//     centroid with intensity Le x area x cos, each with one hard shadow ray:
//       diffuse  kd / pi x E,   specular  ks (n + 2) / (2 pi) cos^n(alpha) x E,
//     E the irradiance the light gives the surface, alpha the angle between the light direction and
//     the mirror direction: the energy-normalised Phong model of the physical half, so for these
//     lights path A's direct light equals nytr-render's;
//   * an ambient term, the classical stand-in for light from the environment: kd x the environment's
//     mean radiance (exact for an unoccluded diffuse surface under a constant environment), counted as
//     indirect diffuse;
//   * mirror reflection and refraction (Fresnel weighted for dielectrics) to a depth limit, counted
//     as indirect specular; what the mirror shows is that surface's effected colour;
//   * emission of the surface and, for rays leaving the scene, the environment.
#pragma once

#include <cstdint>
#include <vector>

#include "effector/breakdown.h"
#include "effector/effects.h"
#include "world/world.h"

namespace nytr::effector {

struct WhittedSettings {
  int max_depth = 8;  // reflection / refraction bounces
};

// The ray cone that sets texture filter widths (docs/RENDERING.md): its width at the ray's origin
// and its spread per unit distance; mirrors and glass keep the spread.
struct RayCone {
  float width = 0.f, spread = 0.f;
};

// What a light-integration node shows of a surface to a ray, as path A shades it: the shading point
// (N: the BSDF's shading normal turned to the viewer, so both faces shade alike; wo = -ray.d), the
// view response, the emission towards the ray, whether the ray is on the geometric front side, and
// the geometric normal turned to the viewer.
struct ViewedSurface {
  pbs::ShadingPoint sp;
  pbs::ViewResponse vr;
  Color Le{0.f};
  bool front = true;
  Vec3 Ng{0.f};
};
ViewedSurface view_surface(const world::World& world, const world::SurfaceInteraction& si, const intersect::Ray& ray,
                           float footprint, const pbs::CompiledMaterial& material);

// The perfect mirror and refraction directions a view response scatters the view `wo` into, with
// their weights (Fresnel at the actual angle for dielectrics; the view response holds the
// normal-incidence values): what path A traces, and path C live follows through mirrors and glass.
// `N` is the shading normal turned to the viewer, `N_surface` the interaction's shading normal,
// `front` whether `wo` is on the geometric front side. `radiance_scaling` divides the transmission by
// the relative IOR squared, as the physical dielectric does (radiance crossing into a denser medium
// is compressed); path A leaves it out (it cancels for light that enters and leaves), path C live,
// which substitutes for the physical light, keeps it.
struct SpecularLobes {
  int count = 0;
  Vec3 wi[2];
  Color weight[2];
};
SpecularLobes specular_lobes(const pbs::ViewResponse& vr, const Vec3& wo, const Vec3& N, const Vec3& N_surface,
                             bool front, bool radiance_scaling);

class WhittedTracer {
 public:
  // `programs[i]` is the effector program of world material i (one per material).
  WhittedTracer(const world::World& world, const std::vector<EffectProgram>& programs, WhittedSettings settings);

  // Colour arriving along `ray` (after effects), for the camera sample at `film`. `light` receives the
  // breakdown of the first light-integration node at the surface hit (the environment's light as
  // emission when the ray escapes); `hit` whether a surface was hit, and `si` that surface.
  // `cone` is the ray's (the camera's for a primary ray: camera.cone_width() / cone_spread()).
  Color trace(const intersect::Ray& ray, RayCone cone, Vec2 film, int depth, LightBreakdown* light, bool* hit,
              world::SurfaceInteraction* si, uint64_t& rays) const;

  // The breakdown of light-integration node `material` at `si`, hit by `ray` whose cone is
  // `footprint` wide there; `sp` receives the shading point (normal after normal maps and bumps,
  // turned to the viewer).
  LightBreakdown shade(const world::SurfaceInteraction& si, const intersect::Ray& ray, float footprint, RayCone cone,
                       const pbs::CompiledMaterial& material, Vec2 film, int depth, pbs::ShadingPoint* sp,
                       uint64_t& rays) const;

  // The ambient radiance (mean environment radiance; 0 without an environment light).
  Color ambient() const { return ambient_; }

 private:
  // Adds `c` (what a reflected or refracted ray brought) to b's groups, in the proportion of the
  // groups of the light it came from (`from`); to group 0 when that light has none.
  void add_to_groups(LightBreakdown& b, const Color& c, const LightBreakdown& from) const;

  const world::World& world_;
  const std::vector<EffectProgram>& programs_;
  WhittedSettings settings_;
  Color ambient_{0.f};
  int env_group_ = -1;
  int groups_ = 0;
};

}  // namespace nytr::effector

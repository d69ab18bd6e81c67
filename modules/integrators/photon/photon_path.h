// integrators/photon/photon_path.h — one photon path, shared by the photon maps (photon_map.cpp)
// and stochastic progressive photon mapping (integrators/sppm): a light chosen by power, a ray from
// LightSet::sample_Le with flux Le·|cos| / (pdf_pos · pdf_dir · pmf), followed with the nodes' light
// response (TransportMode::importance) and the adjoint shading-normal factor (Veach 1997, §5.3),
// Russian roulette by albedo (Jensen 2001, §5.2).
#pragma once

#include <algorithm>
#include <cmath>

#include "pbs/bsdf.h"
#include "pbs/material.h"
#include "sampling/sampler.h"
#include "world/world.h"

namespace nytr::integrators::photon {

// What a photon path shows at a surface with a non-specular lobe.
struct PhotonHit {
  const world::SurfaceInteraction& si;
  const pbs::BSDF& bsdf;
  Vec3 wo;              // towards where the photon came from
  Color flux;           // the path's flux (not yet divided by the number of paths emitted)
  int depth;            // 0: the first surface after the light (direct light)
  bool specular_chain;  // every bounce before this one was specular (paths L S* here)
};

// Traces one photon path with `sampler` (started by the caller): dimensions 0-4 emit it, then four
// per bounce. `visit(const PhotonHit&)` is called at each hit with a non-specular lobe and returns
// false to end the path there. Returns the rays traced.
template <class Visit>
uint64_t trace_photon_path(const world::World& w, sampling::Sampler& sampler, int max_depth, Visit&& visit) {
  uint64_t rays = 0;
  float pmf = 0.f;
  const int li = w.lights.choose(sampler.get_1d(), &pmf);
  const Vec2 u_pos = sampler.get_2d(), u_dir = sampler.get_2d();
  if (li < 0 || !(pmf > 0.f)) return rays;
  auto es = w.lights.sample_Le(w.lights[size_t(li)], u_pos, u_dir);
  if (!es || !(es->pdf_pos > 0.f) || !(es->pdf_dir > 0.f)) return rays;
  const bool has_normal = glm::dot(es->n, es->n) > 0.f;
  const float cosine = has_normal ? std::abs(glm::dot(es->n, es->dir)) : 1.f;
  Color flux = es->Le * (cosine / (es->pdf_pos * es->pdf_dir * pmf));
  if (is_black(flux) || !is_finite(flux)) return rays;
  intersect::Ray ray = has_normal ? w.spawn(es->p, es->n, es->dir) : intersect::Ray{es->p, es->dir};
  bool specular_chain = true;
  for (int depth = 0; depth < max_depth; ++depth) {
    intersect::Hit hit;
    ++rays;
    if (!w.intersector->intersect(ray, hit)) break;
    world::SurfaceInteraction si = w.interaction(ray, hit);
    const pbs::CompiledMaterial& mat = *si.material;
    pbs::ShadingPoint sp;
    pbs::CompiledMaterial::Registers regs;
    if (mat.reads_shading_point()) {
      sp = w.shading_point(si, ray, 0.f);
      mat.eval_textures(sp, regs);
    }
    pbs::BSDF bsdf(Frame(si.N), si.Ng);
    mat.build_bsdf(sp, regs, bsdf);
    if (bsdf.lobe_count() == 0) break;
    const Vec3 wo = -ray.d;
    if (bsdf.has_non_specular() && !visit(PhotonHit{si, bsdf, wo, flux, depth, specular_chain})) break;
    const float uc = sampler.get_1d();
    const Vec2 u = sampler.get_2d();
    const float u_rr = sampler.get_1d();
    auto bs = bsdf.sample(wo, uc, u, pbs::TransportMode::importance);  // the light response
    if (!bs || is_black(bs->weight)) break;
    // The adjoint of shading normals: a light path carries f* = f |wo·ns| |wi·ng| / (|wo·ng| |wi·ns|),
    // as bdpt's and lt's light subpaths do.
    const Vec3& ns = bsdf.frame().n;
    const float num = std::abs(glm::dot(wo, ns)) * std::abs(glm::dot(bs->wi, si.Ng));
    const float den = std::abs(glm::dot(wo, si.Ng)) * std::abs(glm::dot(bs->wi, ns));
    if (!(den > 0.f)) break;
    const Color weight = bs->weight * (num / den);
    if (!bs->is_specular()) specular_chain = false;
    // Russian roulette by albedo: survive with the sampled throughput's largest channel, so the
    // surviving photon keeps about its power.
    const float q = std::min(1.f, max_component(weight));
    if (!(q > 0.f) || u_rr >= q) break;
    flux *= weight / q;
    ray = w.spawn(si.P, si.Ng, bs->wi);
  }
  return rays;
}

}  // namespace nytr::integrators::photon

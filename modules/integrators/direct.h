// integrators/direct.h — direct lighting: next-event estimation with multiple importance sampling.
//
// Shared by every integrator that connects surface points to lights (path tracing today; the final
// gather and irradiance cache later). Veach 1997, ch. 9: power heuristic with β = 2.
#pragma once

#include "core/math.h"
#include "lights/lights.h"
#include "pbs/bsdf.h"
#include "render/world.h"

namespace nytr::integrators {

inline float power_heuristic(float pdf_a, float pdf_b) {
  float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
  if (std::isinf(a)) return 1.f;
  return a + b > 0.f ? a / (a + b) : 0.f;
}

struct DirectSample {
  Color L{0.f};       // contribution to add (already divided by the pdfs, MIS-weighted)
  int light = -1;     // index of the light
  bool valid = false;
  // What the light breakdown needs: the light's direction, and the contribution as if nothing
  // shadowed it, by light sampling alone (f Li cos / pdf, unbiased on its own); set whenever the
  // light sample reached the shadow test, occluded or not.
  Vec3 wi{0.f};
  Color unshadowed{0.f};
};

// One light sample at a surface point: chooses a light by power, samples it, traces the shadow ray.
inline DirectSample sample_direct(const render::World& w, const render::SurfaceInteraction& si, const pbs::BSDF& bsdf,
                                  const Vec3& wo, float u_light, Vec2 u, uint64_t& rays) {
  DirectSample out;
  float pmf = 0.f;
  int li = w.lights.choose(u_light, &pmf);
  if (li < 0 || !(pmf > 0.f)) return out;
  const lights::Light& light = w.lights[size_t(li)];
  auto ls = w.lights.sample_Li(light, si.P, u);
  if (!ls || !(ls->pdf > 0.f) || is_black(ls->L)) return out;
  float bsdf_pdf = 0.f;
  // The BSDF's own frame: a normal map may have perturbed it away from si.N.
  Color f = bsdf.f_pdf(wo, ls->wi, &bsdf_pdf) * std::abs(glm::dot(ls->wi, bsdf.frame().n));
  if (is_black(f)) return out;
  float light_pdf = pmf * ls->pdf;
  out.wi = ls->wi;
  out.unshadowed = f * ls->L / light_pdf;
  ++rays;
  if (w.intersector->occluded(w.spawn_to(si.P, si.Ng, ls->wi, ls->dist))) return out;
  float weight = ls->delta ? 1.f : power_heuristic(light_pdf, bsdf_pdf);
  out.L = f * ls->L * (weight / light_pdf);
  out.light = li;
  out.valid = true;
  return out;
}

}  // namespace nytr::integrators

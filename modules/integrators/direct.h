// integrators/direct.h — direct lighting: next-event estimation with multiple importance sampling.
//
// Shared by every integrator that connects surface points to lights (path tracing today; the final
// gather and irradiance cache later). Veach 1997, ch. 9: power heuristic with β = 2.
#pragma once

#include "core/math.h"
#include "lights/lights.h"
#include "pbs/bsdf.h"
#include "world/world.h"

namespace nytr::integrators {

inline float power_heuristic(float pdf_a, float pdf_b) {
  float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
  if (std::isinf(a)) return 1.f;
  return a + b > 0.f ? a / (a + b) : 0.f;
}

struct DirectSample {
  Color L{0.f};    // contribution to add (already divided by the pdfs, MIS-weighted)
  int light = -1;  // index of the light
  bool valid = false;
  // What the light breakdown needs: the light's direction, and the contribution as if nothing
  // shadowed it, by light sampling alone (f Li cos / pdf, unbiased on its own); set whenever the
  // light sample reached the shadow test, occluded or not.
  Vec3 wi{0.f};
  Color unshadowed{0.f};
};

// How the direct light at a vertex is estimated (integrator setting `direct`): light samples and
// BSDF-sampled hits on lights combined by the power heuristic (mis), light samples only (light), or
// BSDF sampling only (bsdf: no shadow rays; delta lights are then never reached).
enum class DirectMode : uint8_t { mis, light, bsdf };

// One light sample at a surface point: the light `li` (chosen with probability `pmf`) sampled with
// `u`, the shadow ray traced. `light_count` light samples are taken at the vertex (each weighted
// 1 / light_count by the caller): the power heuristic counts them (Veach 1997 §9.2.4, n_i p_i), and
// `mis` false weights the sample 1 (direct = light).
inline DirectSample sample_direct_light(const world::World& w, const world::SurfaceInteraction& si,
                                        const pbs::BSDF& bsdf, const Vec3& wo, int li, float pmf, Vec2 u,
                                        uint64_t& rays, float light_count = 1.f, bool mis = true) {
  DirectSample out;
  if (li < 0 || !(pmf > 0.f)) return out;
  const lights::Light& light = w.lights[size_t(li)];
  auto ls = w.lights.sample_Li(light, si.P, u);
  if (!ls || !(ls->pdf > 0.f) || is_black(ls->L)) return out;
  float bsdf_pdf = 0.f;
  // The BSDF's own frame: a normal map may have perturbed it away from si.N.
  Color f = bsdf.f_pdf(wo, ls->wi, &bsdf_pdf) * std::abs(glm::dot(ls->wi, bsdf.frame().n));
  if (is_black(f)) return out;
  float light_pdf = pmf * ls->pdf;
  float inv_light_pdf = 1.f / light_pdf;
  out.wi = ls->wi;
  Color fL = f * ls->L;
  out.unshadowed = fL * inv_light_pdf;
  ++rays;
  if (w.intersector->occluded(w.spawn_to(si.P, si.Ng, ls->wi, ls->dist))) return out;
  float weight = ls->delta || !mis ? 1.f : power_heuristic(light_count * light_pdf, bsdf_pdf);
  out.L = fL * (weight * inv_light_pdf);
  out.light = li;
  out.valid = true;
  return out;
}

// One light sample: chooses a light by power with `u_light`, samples it with `u`.
inline DirectSample sample_direct(const world::World& w, const world::SurfaceInteraction& si, const pbs::BSDF& bsdf,
                                  const Vec3& wo, float u_light, Vec2 u, uint64_t& rays) {
  float pmf = 0.f;
  int li = w.lights.choose(u_light, &pmf);
  return sample_direct_light(w, si, bsdf, wo, li, pmf, u, rays);
}

// The same from one 2D number: u.x chooses the light and, re-stretched within the chosen light's
// share, goes on with u.y to sample the point on it. The 2D points of a pixel's samples thus stay
// stratified over all the lights together (a quad light made of two triangles is sampled as one
// net, not as two random halves of one), and no separate light-choice number is drawn.
inline DirectSample sample_direct(const world::World& w, const world::SurfaceInteraction& si, const pbs::BSDF& bsdf,
                                  const Vec3& wo, Vec2 u, uint64_t& rays, float light_count = 1.f, bool mis = true) {
  float pmf = 0.f;
  int li = w.lights.choose(u.x, &pmf, &u.x);
  return sample_direct_light(w, si, bsdf, wo, li, pmf, u, rays, light_count, mis);
}

}  // namespace nytr::integrators

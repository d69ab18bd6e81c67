// integrators/pt/path_tracer.h — unidirectional path tracing ("pt").
//
// Next-event estimation at every non-specular vertex, MIS against BSDF sampling for hits on area
// lights and the environment, Russian roulette after `rr_depth` bounces (survival the square root
// of the throughput, with the η² correction of pbrt-v4), and a high safety depth limit only. Each contribution is
// tagged with the light it came from (light groups) and the number of scattering events before it reached the light: 0
// = emission seen directly, 1 = direct, more = indirect.
#pragma once

#include <vector>

#include "film/film.h"
#include "integrators/integrator.h"
#include "intersect/intersector.h"

namespace nytr::integrators {

class PathTracer : public Integrator {
 public:
  explicit PathTracer(const world::World& world);
  void render_tile(const world::World& world, const Tile& tile, film::Film& film, TileStats& stats) const override;
  std::string name() const override { return "pt"; }
};

// The physical part's answer to the effector's question (path C live, DESIGN.md §1): the light
// leaving the first hit of `ray` back along it, estimated by `samples` paths of this integrator
// from that hit, broken down as the film's effect channels (docs/RENDERING.md). `cone_width` and
// `cone_spread` give the ray's texture footprint (a camera's: Camera::cone_width/cone_spread). A
// pure function of (scene seed, query, samples): `query` numbers the point the way a pixel numbers
// camera samples, so the effector can ask for any points, in any order, on any thread.
struct LightEstimate {
  Color L{0.f}, emission{0.f}, direct{0.f}, indirect{0.f};  // means over the samples
  film::EffectSample fx;                                    // the breakdown (means)
  std::vector<Color> groups;                                // per light group (means)
  bool hit = false;                                         // false: the ray escaped (L = environment)
  uint64_t rays = 0;
};
LightEstimate estimate_light(const world::World& world, const intersect::Ray& ray, float cone_width, float cone_spread,
                             uint32_t query, uint32_t samples);

}  // namespace nytr::integrators

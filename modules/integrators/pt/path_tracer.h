// integrators/pt/path_tracer.h — unidirectional path tracing ("pt").
//
// Next-event estimation at every non-specular vertex, MIS against BSDF sampling for hits on area
// lights and the environment, Russian roulette after `rr_depth` bounces (throughput-based, with the
// η² correction of pbrt-v4), and a high safety depth limit only. Each contribution is tagged with
// the light it came from (light groups) and the number of scattering events before it reached the
// light: 0 = emission seen directly, 1 = direct, more = indirect.
#pragma once

#include "integrators/integrator.h"

namespace nytr::integrators {

class PathTracer : public Integrator {
 public:
  explicit PathTracer(const render::World& world);
  void render_tile(const render::World& world, const Tile& tile, film::Film& film, TileStats& stats) const override;
  std::string name() const override { return "pt"; }
};

}  // namespace nytr::integrators

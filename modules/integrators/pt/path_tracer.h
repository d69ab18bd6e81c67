// integrators/pt/path_tracer.h — unidirectional path tracing ("pt").
//
// Next-event estimation at every non-specular vertex, MIS against BSDF sampling for hits on area
// lights and the environment, Russian roulette after `rr_depth` bounces (survival the square root
// of the throughput, with the η² correction of pbrt-v4), and a high safety depth limit only. Each
// contribution is tagged with the light it came from (light groups) and the number of scattering
// events before it reached the light: 0 = emission seen directly, 1 = direct, more = indirect.
//
// Settings (beyond the shared ones): direct = mis | light | bsdf (integrators/direct.h),
// light_samples (light samples per vertex), indirect = path (the indirect module: integrators/
// indirect.h). PT also answers radiance queries (integrators/integrator.h RadianceQuery).
#pragma once

#include <memory>
#include <vector>

#include "integrators/integrator.h"

namespace nytr::integrators {

std::vector<SettingDoc> path_tracer_settings();
std::unique_ptr<Integrator> make_path_tracer(const scene::Params& settings);
class Indirect;
// The same with the given indirect module instead of the `indirect` setting's (tests, and
// integrators that bring their own).
std::unique_ptr<Integrator> make_path_tracer(const scene::Params& settings, std::unique_ptr<Indirect> indirect);
// Radiance queries answered by path tracing with the scene's shared settings (mis, one light
// sample).
std::unique_ptr<RadianceQuery> make_path_tracer_query(const world::World& world);

}  // namespace nytr::integrators

// integrators/lt/light_tracer.h — light tracing ("lt"): per camera sample one light subpath
// (integrators/bdpt/paths.h: chosen by power, LightSet::sample_Le, the light response of the
// BSDFs), each of its surface vertices connected to the camera through Camera::sample_Wi and
// splatted onto the pixel it is seen in (strategies t = 1, s >= 2 of bdpt, unweighted). The camera
// ray itself gives the primary-hit channels and the light seen directly (an emitter or the
// environment; s = 0, t = 2), so every path is sampled by exactly one strategy. Light reaching the
// camera by a delta lobe (seen in a perfect mirror or through clear glass) cannot be connected and
// is missing: lt is unbiased for scenes without such views only. Point and spot lights are not seen
// directly (as in pt).
#pragma once

#include <memory>
#include <vector>

#include "integrators/integrator.h"

namespace nytr::integrators {

std::vector<SettingDoc> light_tracer_settings();
std::unique_ptr<Integrator> make_light_tracer(const scene::Params& settings);

}  // namespace nytr::integrators

// integrators/bdpt/bdpt.h — bidirectional path tracing ("bdpt"; Veach 1997 ch. 10, with the
// structure of pbrt-v3 §16.3) and light tracing ("lt", integrators/lt/), which share its subpaths.
//
// Per camera sample: a camera subpath z0 (the camera) .. z_{t-1} and a light subpath y0 (a point on
// a light, or on the distant lights' disk) .. y_{s-1}, both random walks with Russian roulette
// (light subpaths scatter with the BSDF's light response, pbs::TransportMode::importance, and the
// shading-normal correction of Veach §5.3). Every strategy (s, t) joins them: s = 0 the camera
// subpath reaches a light (or escapes to the environment or a sun); s = 1 a light sample from z_{t-1}
// (next-event estimation); t = 1 y_{s-1} connected to the camera through Camera::sample_Wi and
// splatted onto the pixel it is seen in; otherwise y_{s-1} and z_{t-1} joined by a shadow ray. The
// contributions are weighted by the power heuristic, computed by the recursive form (Veach §10.2;
// pbrt-v3 MISWeight): the ratios of the densities with which the neighbouring strategies would have
// produced the same path, from the forward and reverse area densities stored at every vertex.
// Delta lobes and delta lights: a vertex sampled by a delta lobe cannot be connected (its density
// counts as 1 in the ratios, both ways); delta lights are reached only by s >= 1.
//
// Channels: the primary-hit data (depth, P, N, albedo, ids, alpha) from z1; the split by scattering
// count s + t - 3 (emission 0, direct 1, indirect more; s + t - 2 vertices between the ends); light
// groups from the light the path starts at. Setting strategies = true writes, for every path length
// up to strategy_depth, one layer per strategy ("strategy.s<S>t<T>", MIS-weighted: they sum to the
// beauty) and "strategy.longer" for the longer paths, and Veach's unweighted images
// ("unweighted.s<S>t<T>": each strategy's own estimate, for checking that every strategy converges).
// The fx.* effect channels (the light breakdown) are pt's definitions; t = 1 splats carry theirs.
//
// light_paths and connections below 1 trace the light subpath (and join the inner vertices) for
// that share of the camera samples only, chosen by a sampler dimension; MIS weighs each strategy by
// how often it is taken (paths.h, StrategyCounts), so every setting converges to the same image.
#pragma once

#include <memory>
#include <vector>

#include "integrators/integrator.h"

namespace nytr::integrators {

std::vector<SettingDoc> bdpt_settings();
std::unique_ptr<Integrator> make_bdpt(const scene::Params& settings);

}  // namespace nytr::integrators

// integrators/whitted/whitted.h — Whitted-style ray tracing on the physical renderer ("whitted"):
// at every hit the emission (seen directly or through delta lobes), the direct light of every light
// (light_samples light samples each, shadow rays, no MIS: pt's direct = light for each light in
// turn), and the delta lobes (perfect mirror, glass) followed by sampling them; diffuse and glossy
// interreflection is left out, so it is biased (dark where pt shows bounce light) and fast: the
// physical counterpart of path A's tracer (effector/whitted.h). Settings: light_samples.
#pragma once

#include <memory>
#include <vector>

#include "integrators/integrator.h"

namespace nytr::integrators {

std::vector<SettingDoc> whitted_settings();
std::unique_ptr<Integrator> make_whitted(const scene::Params& settings);

}  // namespace nytr::integrators

// The toon_ramp effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::toon_ramp. Its manual: modules/pbs/registry_effector.cpp; its formula: toon_ramp()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_toon_ramp(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::toon_ramp;
  e.toon.bands = c.integer(n, "bands", 1, 64);
  e.toon.dark = c.constant_color(n, "dark");
  e.toon.light = c.constant_color(n, "light");
  e.toon.softness = c.scalar(n, "softness", 0.f, 1.f);
  e.toon.range = c.scalar(n, "range", 0.f, 1e30f, true);
}

}  // namespace nytr::effector

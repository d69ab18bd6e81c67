// The shadow_emphasis effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::shadow_emphasis. Its manual: modules/pbs/registry_effector.cpp; its formula: shadow_emphasis()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_shadow_emphasis(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::shadow_emphasis;
  e.color = c.color(n, "color");
  e.a = c.scalar(n, "strength", 0.f, 1.f);
}

}  // namespace nytr::effector

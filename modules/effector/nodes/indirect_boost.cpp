// The indirect_boost effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::indirect_boost. Its manual: modules/pbs/registry_effector.cpp; its formula: indirect_boost()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_indirect_boost(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::indirect_boost;
  e.a = c.scalar(n, "factor", 0.f, 1e30f);
  e.color = c.color(n, "color");
}

}  // namespace nytr::effector

// The posterize effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::posterize. Its manual: modules/pbs/registry_effector.cpp; its formula: posterize()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_posterize(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::posterize;
  e.levels = c.integer(n, "levels", 2, 256);
  e.range = c.scalar(n, "range", 0.f, 1e30f, true);
}

}  // namespace nytr::effector

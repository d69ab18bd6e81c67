// The multiply effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::multiply. Its manual: modules/pbs/registry_effector.cpp; its formula: multiply()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_multiply(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::multiply;
  e.color = c.color(n, "color");
  e.a = c.scalar(n, "amount", 0.f, 1.f);
}

}  // namespace nytr::effector

// The halftone effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::halftone. Its manual: modules/pbs/registry_effector.cpp; its formula: halftone()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_halftone(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::halftone;
  e.a = c.scalar(n, "cell", 1.f, 1000.f);
  e.b = c.scalar(n, "angle", -1e6f, 1e6f);
  e.color = c.color(n, "color");
  e.range = c.scalar(n, "range", 0.f, 1e30f, true);
}

}  // namespace nytr::effector

// The screen effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::screen. Its manual: modules/pbs/registry_effector.cpp; its formula: screen()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_screen(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::screen;
  e.color = c.color(n, "color");
  e.a = c.scalar(n, "amount", 0.f, 1.f);
}

}  // namespace nytr::effector

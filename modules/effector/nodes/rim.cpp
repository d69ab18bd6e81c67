// The rim effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::rim. Its manual: modules/pbs/registry_effector.cpp; its formula: rim_light()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_rim(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::rim;
  e.color = c.color(n, "color");
  e.a = c.scalar(n, "width", 0.f, 1.f, true);
  e.b = c.scalar(n, "intensity", 0.f, 1e30f);
}

}  // namespace nytr::effector

// The hatching effect node's compile step: its parameters, checked, into an EffectNode of type
// EffectType::hatching. Its manual: modules/pbs/registry_effector.cpp; its formula: hatching()
// (effects.h), evaluated by EffectProgram::evaluate.
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"

namespace nytr::effector {

void compile_hatching(EffectCompiler& c, const pbs::Node& n, EffectNode& e) {
  e.type = EffectType::hatching;
  e.a = c.scalar(n, "spacing", 1.f, 1000.f);
  e.b = c.scalar(n, "angle", -1e6f, 1e6f);
  e.cross = n.inputs.at("cross").value.get<bool>();
  e.color = c.color(n, "color");
  e.range = c.scalar(n, "range", 0.f, 1e30f, true);
}

}  // namespace nytr::effector

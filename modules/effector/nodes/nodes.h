// effector/nodes/nodes.h — the effect nodes the effector compiles, one line each.
//
// X(name) declares `compile_name` (effector/nodes/name.cpp), which reads the node's parameters into
// its EffectNode; compile_effects() finds it by the node's type. The node's manual is its entry in
// modules/pbs/registry_effector.cpp (pbs validates the graphs of both halves), its formula in
// effects.h/.cpp, its evaluation a case of EffectProgram::evaluate (no default: -Werror=switch).
// modules/pbs/README.md has the recipe. The outline is not here: it is image space, compiled by
// EffectCompiler::run as the material's output.
#pragma once

#include <string>

#include "effector/effects.h"

#define NYTR_EFFECT_NODES(X) \
  X(toon_ramp)               \
  X(posterize)               \
  X(shadow_emphasis)         \
  X(indirect_boost)          \
  X(rim)                     \
  X(tint)                    \
  X(multiply)                \
  X(screen)                  \
  X(overlay)                 \
  X(hatching)                \
  X(halftone)

namespace nytr::pbs {
struct Node;
}

namespace nytr::effector {

class EffectCompiler;
using EffectCompileFn = void (*)(EffectCompiler& c, const pbs::Node& n, EffectNode& e);

#define NYTR_DECLARE_EFFECT(name) void compile_##name(EffectCompiler& c, const pbs::Node& n, EffectNode& e);
NYTR_EFFECT_NODES(NYTR_DECLARE_EFFECT)
#undef NYTR_DECLARE_EFFECT

// The compile step of effect node type `type`; nullptr for a type the effector does not compile.
EffectCompileFn effect_compile_fn(const std::string& type);

}  // namespace nytr::effector

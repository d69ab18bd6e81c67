// pbs/nodes/blend.h — evaluation of the blend texture node (TexOpKind::blend), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: blend.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_blend(const TexOp& op, const ShadingPoint& sp, const Registers& regs, const TextureProgram& program) {
  float f = std::clamp(sc(op, regs, 2), 0.f, 1.f);
  return in(op, regs, 0) * (1.f - f) + in(op, regs, 1) * f;
}

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/slope.h — evaluation of the slope texture node (TexOpKind::slope), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: slope.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_slope(const TexOp& op, const ShadingPoint& sp, const Registers& regs, const TextureProgram& program) {
  const Vec3& n = uses_world(op.mode) ? sp.N : sp.N_object;
  return Color(std::acos(std::clamp(std::abs(n[up_axis(op.mode)]), 0.f, 1.f)) * (180.f / kPi));
}

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/value_noise.h — evaluation of the value_noise texture node (TexOpKind::value_noise), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: value_noise.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_value_noise(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                              const TextureProgram& program) {
  return Color(value_noise(coordinates(Coordinates(op.mode), sp) * sc(op, regs, 0), seed(sc(op, regs, 4))));
}

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/fractal_noise.h — evaluation of the fractal_noise texture node (TexOpKind::fractal_noise), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: fractal_noise.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_fractal_noise(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                                const TextureProgram& program) {
  return Color(fractal_noise(coordinates(Coordinates(op.mode), sp) * sc(op, regs, 0), sc(op, regs, 1), sc(op, regs, 2),
                             sc(op, regs, 3), seed(sc(op, regs, 4))));
}

}  // namespace nytr::pbs::texture_eval

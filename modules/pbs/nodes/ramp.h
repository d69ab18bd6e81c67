// pbs/nodes/ramp.h — evaluation of the ramp texture node (TexOpKind::ramp), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: ramp.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_ramp(const TexOp& op, const ShadingPoint& sp, const Registers& regs, const TextureProgram& program) {
  float lo = sc(op, regs, 1), hi = sc(op, regs, 2);
  float t = hi != lo ? (sc(op, regs, 0) - lo) / (hi - lo) : 0.f;
  return program.ramps[op.data].eval(t);
}

}  // namespace nytr::pbs::texture_eval

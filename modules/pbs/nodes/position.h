// pbs/nodes/position.h — evaluation of the position texture node (TexOpKind::position), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: position.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_position(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                           const TextureProgram& program) {
  return op.mode ? sp.P : sp.P_object;
}

}  // namespace nytr::pbs::texture_eval

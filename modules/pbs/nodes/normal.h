// pbs/nodes/normal.h — evaluation of the normal texture node (TexOpKind::normal), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: normal.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_normal(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                         const TextureProgram& program) {
  return op.mode ? sp.N : sp.N_object;
}

}  // namespace nytr::pbs::texture_eval

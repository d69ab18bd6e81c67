// pbs/nodes/uv.h — evaluation of the uv texture node (TexOpKind::uv), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: uv.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_uv(const TexOp& op, const ShadingPoint& sp, const Registers& regs, const TextureProgram& program) {
  return Color(sp.uv, 0.f);
}

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/elevation.h — evaluation of the elevation texture node (TexOpKind::elevation), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: elevation.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_elevation(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                            const TextureProgram& program) {
  const Vec3& p = uses_world(op.mode) ? sp.P : sp.P_object;
  return Color(p[up_axis(op.mode)]);
}

}  // namespace nytr::pbs::texture_eval

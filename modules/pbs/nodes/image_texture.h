// pbs/nodes/image_texture.h — evaluation of the image_texture texture node (TexOpKind::image), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: image_texture.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_image_texture(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                                const TextureProgram& program) {
  Color uvw = in(op, regs, 1);
  return program.files->lookup(op.data, Vec2(uvw.x, uvw.y), sp.duv_dx, sp.duv_dy, Wrap(op.mode),
                               TexelFilter(op.mode2)) *
         in(op, regs, 0);
}

}  // namespace nytr::pbs::texture_eval

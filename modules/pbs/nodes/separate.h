// pbs/nodes/separate.h — evaluation of the separate texture node (TexOpKind::separate), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: separate.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_separate(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                           const TextureProgram& program) {
  Color c = in(op, regs, 0);
  switch (op.mode) {
    case 0:
    case 1:
    case 2:
      return Color(c[op.mode]);
    case 3:
      return Color(luminance(c));
    default:  // 4: average
      return Color((c.r + c.g + c.b) / 3.f);
  }
}

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/facing_ratio.h — evaluation of the facing_ratio texture node (TexOpKind::facing_ratio), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: facing_ratio.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_facing_ratio(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                               const TextureProgram& program) {
  return Color(std::abs(glm::dot(sp.N, sp.wo)));
}

}  // namespace nytr::pbs::texture_eval

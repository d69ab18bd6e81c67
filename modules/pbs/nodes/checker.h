// pbs/nodes/checker.h — evaluation of the checker texture node (TexOpKind::checker), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: checker.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_checker(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                          const TextureProgram& program) {
  Vec3 p = coordinates(Coordinates(op.mode), sp) * sc(op, regs, 2);
  int64_t sum = int64_t(std::floor(p.x)) + int64_t(std::floor(p.y)) +
                (Coordinates(op.mode) == Coordinates::uv ? 0 : int64_t(std::floor(p.z)));
  return (sum & 1) ? in(op, regs, 1) : in(op, regs, 0);
}

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/grid.h — evaluation of the grid texture node (TexOpKind::grid), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: grid.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_grid(const TexOp& op, const ShadingPoint& sp, const Registers& regs, const TextureProgram& program) {
  Vec3 p = coordinates(Coordinates(op.mode), sp) * sc(op, regs, 2);
  float half = 0.5f * std::clamp(sc(op, regs, 3), 0.f, 1.f);
  int axes = Coordinates(op.mode) == Coordinates::uv ? 2 : 3;
  bool line = false;
  for (int a = 0; a < axes; ++a) {
    float f = p[a] - std::floor(p[a]);
    line = line || f < half || f > 1.f - half;
  }
  return line ? in(op, regs, 0) : in(op, regs, 1);
}

}  // namespace nytr::pbs::texture_eval

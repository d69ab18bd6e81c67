// pbs/nodes/aspect.h — evaluation of the aspect texture node (TexOpKind::aspect), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: aspect.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

inline Color eval_aspect(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                         const TextureProgram& program) {
  // The compass direction the slope faces (downhill), clockwise from north. Z up: north +y,
  // east +x. Y up: north -z, east +x.
  const Vec3& n = uses_world(op.mode) ? sp.N : sp.N_object;
  float east = n.x, north = up_axis(op.mode) == 2 ? n.y : -n.z;
  float deg = east == 0.f && north == 0.f ? 0.f : std::atan2(east, north) * (180.f / kPi);
  return Color(deg < 0.f ? deg + 360.f : deg);
}

}  // namespace nytr::pbs::texture_eval

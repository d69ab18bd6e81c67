// pbs/nodes/object_id.h — evaluation of the object_id texture node (TexOpKind::object_id), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: object_id.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"
#include "sampling/hash.h"

namespace nytr::pbs::texture_eval {

inline Color eval_object_id(const TexOp& op, const ShadingPoint& sp, const Registers& regs,
                            const TextureProgram& program) {
  if (op.mode == 0) return Color(float(sp.object_id));
  uint64_t h = sampling::hash(sp.object_id, seed(sc(op, regs, 0)));
  return Color(float(h & 0xffff), float((h >> 16) & 0xffff), float((h >> 32) & 0xffff)) * (1.f / 65535.f);
}

}  // namespace nytr::pbs::texture_eval

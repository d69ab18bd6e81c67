// pbs/nodes/texture_eval.h — what the texture nodes' evaluation functions (nodes/*.h) share. Each
// is inlined into the one switch of TextureProgram::run (texture.cpp), so a program is straight-line
// register code with no call per op.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/math.h"
#include "pbs/texture.h"

namespace nytr::pbs::texture_eval {

using Registers = TextureProgram::Registers;

// Input k of an op: its constant or the register it reads.
inline Color in(const TexOp& op, const Registers& regs, int k) { return TextureProgram::get(op.in[size_t(k)], regs); }
inline float sc(const TexOp& op, const Registers& regs, int k) { return in(op, regs, k).r; }

// Where procedural patterns are evaluated.
inline Vec3 coordinates(Coordinates c, const ShadingPoint& sp) {
  switch (c) {
    case Coordinates::uv:
      return Vec3(sp.uv, 0.f);
    case Coordinates::world:
      return sp.P;
    case Coordinates::object:
      return sp.P_object;
  }
  return sp.P_object;  // not reached: the switch covers every Coordinates value
}

// A pattern seed from a parameter value (texture-valued seeds are clamped to [0, 65535] and floored).
inline uint32_t seed(float v) { return uint32_t(std::clamp(v, 0.f, 65535.f)); }

// elevation, slope, aspect: the axis index (0 x, 1 y, 2 z) of "up", and whether world space is used
// (nodes/texture_params.h writes the mode).
inline int up_axis(uint8_t mode) { return mode & 3; }
inline bool uses_world(uint8_t mode) { return mode & 4; }

}  // namespace nytr::pbs::texture_eval

// pbs/nodes/math.h — evaluation of the math texture node (TexOpKind::math), inlined into
// TextureProgram::run (texture.cpp). Its manual and compile step: math.cpp.
#pragma once

#include "pbs/nodes/texture_eval.h"

namespace nytr::pbs::texture_eval {

// One channel of the math node.
inline float apply_math(MathOp op, float a, float b, float lo, float hi, float to_lo, float to_hi) {
  switch (op) {
    case MathOp::add:
      return a + b;
    case MathOp::subtract:
      return a - b;
    case MathOp::multiply:
      return a * b;
    case MathOp::divide:
      return b != 0.f ? a / b : 0.f;
    case MathOp::power: {
      float r = std::pow(a, b);
      return std::isfinite(r) ? r : 0.f;  // negative base with a fractional exponent
    }
    case MathOp::minimum:
      return std::min(a, b);
    case MathOp::maximum:
      return std::max(a, b);
    case MathOp::clamp:
      return std::clamp(a, std::min(lo, hi), std::max(lo, hi));
    case MathOp::remap:
      return hi != lo ? to_lo + (a - lo) * (to_hi - to_lo) / (hi - lo) : to_lo;
    case MathOp::abs:
      return std::abs(a);
    case MathOp::one_minus:
      return 1.f - a;
  }
  return 1.f - a;  // not reached: the switch covers every MathOp
}

inline Color eval_math(const TexOp& op, const ShadingPoint& sp, const Registers& regs, const TextureProgram& program) {
  Color a = in(op, regs, 0), b = in(op, regs, 1), lo = in(op, regs, 2), hi = in(op, regs, 3), tlo = in(op, regs, 4),
        thi = in(op, regs, 5);
  Color r(0.f);
  for (int c = 0; c < 3; ++c) r[c] = apply_math(MathOp(op.mode), a[c], b[c], lo[c], hi[c], tlo[c], thi[c]);
  return r;
}

}  // namespace nytr::pbs::texture_eval

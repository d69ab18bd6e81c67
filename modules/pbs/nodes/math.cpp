// The math texture node: its manual and compile step (its evaluation: nodes/math.h).
#include "pbs/nodes/math.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_math(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::math;
  op.mode = uint8_t(c.choice(
      t, "operation",
      {"add", "subtract", "multiply", "divide", "power", "minimum", "maximum", "clamp", "remap", "abs", "one_minus"}));
  const char* names[] = {"a", "b", "min", "max", "to_min", "to_max"};
  for (int i = 0; i < 6; ++i) op.in[size_t(i)] = c.slot(t, names[i]);
  return c.push(op, t);
}

}  // namespace

NodeSpec math_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"math",
          K::texture,
          S::color,
          "Per-channel arithmetic: add a+b, subtract a-b, multiply a*b, divide a/b (0 where b = 0), power a^b "
          "(0 where undefined), minimum, maximum, clamp (a into [min, max]), remap (a from [min, max] to "
          "[to_min, to_max], not clamped), abs |a|, one_minus 1-a.",
          {{"operation", S::string, "\"multiply\"",
            "add | subtract | multiply | divide | power | minimum | maximum | clamp | remap | abs | one_minus"},
           {"a", S::color, "0", "first operand"},
           {"b", S::color, "1", "second operand"},
           {"min", S::color, "0", "clamp / remap: lower bound of the input range"},
           {"max", S::color, "1", "clamp / remap: upper bound of the input range"},
           {"to_min", S::color, "0", "remap: output for min"},
           {"to_max", S::color, "1", "remap: output for max"}},
          compile_math};
}

}  // namespace nytr::pbs

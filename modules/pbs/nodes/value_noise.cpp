// The value_noise texture node: its manual and compile step (its evaluation: nodes/value_noise.h).
#include "pbs/nodes/value_noise.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_value_noise(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::value_noise;
  op.mode = uint8_t(c.choice(t, "coordinates", kCoordinateNames));
  op.in[0] = c.slot(t, "scale");
  op.in[4] = c.ranged(t, "seed", 0.f, 65535.f);
  return c.push(op, t);
}

}  // namespace

NodeSpec value_noise_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"value_noise",
          K::texture,
          S::color,
          "Value noise in [0, 1] (grey): hashed values on the integer lattice of s p, interpolated with "
          "Perlin's quintic fade (C2 continuous). 3D; over uv, p = (u, v, 0).",
          {{"scale", S::scalar, "4", "lattice cells per unit"},
           {"coordinates", S::string, "\"uv\"", "uv | world | object"},
           {"seed", S::scalar, "0", "a different integer in [0, 65535] gives a different pattern"}},
          compile_value_noise};
}

}  // namespace nytr::pbs

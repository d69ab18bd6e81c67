// The fractal_noise texture node: its manual and compile step (its evaluation: nodes/fractal_noise.h).
#include "pbs/nodes/fractal_noise.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_fractal_noise(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::fractal_noise;
  op.mode = uint8_t(c.choice(t, "coordinates", kCoordinateNames));
  op.in[0] = c.slot(t, "scale");
  op.in[4] = c.ranged(t, "seed", 0.f, 65535.f);
  op.in[1] = c.ranged(t, "octaves", 1.f, 16.f);
  op.in[2] = c.ranged(t, "lacunarity", 1.f, 8.f);
  op.in[3] = c.ranged(t, "gain", 0.f, 1.f);
  return c.push(op, t);
}

}  // namespace

NodeSpec fractal_noise_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"fractal_noise",
          K::texture,
          S::color,
          "Fractal (fBm) noise in [0, 1] (grey): sum over octaves i of gain^i value_noise(lacunarity^i s p), "
          "divided by the sum of the weights; a fractional last octave fades in.",
          {{"scale", S::scalar, "4", "lattice cells per unit of the first octave"},
           {"octaves", S::scalar, "5", "number of octaves in [1, 16]"},
           {"lacunarity", S::scalar, "2", "frequency ratio of successive octaves, in [1, 8]"},
           {"gain", S::scalar, "0.5", "amplitude ratio of successive octaves, in [0, 1]"},
           {"coordinates", S::string, "\"uv\"", "uv | world | object"},
           {"seed", S::scalar, "0", "pattern seed, an integer in [0, 65535]"}},
          compile_fractal_noise};
}

}  // namespace nytr::pbs

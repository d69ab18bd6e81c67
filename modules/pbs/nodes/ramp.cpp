// The ramp texture node: its manual and compile step (its evaluation: nodes/ramp.h).
#include "pbs/nodes/ramp.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

// Hypsometric tints (a conventional lowland-green to snow-white progression over [0, 1]).
const std::vector<std::pair<float, Color>>& hypsometric_ramp() {
  static const std::vector<std::pair<float, Color>> r = {
      {0.00f, Color(0.005f, 0.100f, 0.030f)}, {0.15f, Color(0.050f, 0.250f, 0.050f)},
      {0.35f, Color(0.450f, 0.500f, 0.150f)}, {0.55f, Color(0.500f, 0.300f, 0.100f)},
      {0.75f, Color(0.300f, 0.180f, 0.100f)}, {0.90f, Color(0.600f, 0.600f, 0.600f)},
      {1.00f, Color(0.950f, 0.950f, 0.950f)}};
  return r;
}

}  // namespace

namespace {

TexSlot compile_ramp(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::ramp;
  op.in[0] = c.slot(t, "input");
  op.in[1] = c.slot(t, "min");
  op.in[2] = c.slot(t, "max");
  ColorRamp ramp;
  ramp.interpolation = Interpolation(c.choice(t, "interpolation", {"linear", "constant", "smooth"}));
  int preset = c.choice(t, "preset", {"custom", "hypsometric", "grey"});
  if (preset == 1) {
    for (const auto& [pos, col] : hypsometric_ramp()) {
      ramp.positions.push_back(pos);
      ramp.colors.push_back(col);
    }
  } else if (preset == 2) {
    ramp.positions = {0.f, 1.f};
    ramp.colors = {Color(0.f), Color(1.f)};
  } else {
    for (const nlohmann::json& stop : t.inputs.at("stops").value) {
      ramp.positions.push_back(stop[0].get<float>());
      const nlohmann::json& col = stop[1];
      ramp.colors.push_back(col.is_number() ? Color(col.get<float>())
                                            : Color(col[0].get<float>(), col[1].get<float>(), col[2].get<float>()));
    }
  }
  op.data = uint32_t(c.program().ramps.size());
  c.program().ramps.push_back(std::move(ramp));
  return c.push(op, t);
}

}  // namespace

NodeSpec ramp_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"ramp",
          K::texture,
          S::color,
          "A colour ramp: t = (input - min) / (max - min) picks a colour between the stops (constant below the "
          "first and above the last). preset hypsometric gives conventional elevation tints (green lowlands, "
          "brown mountains, white peaks) over t in [0, 1].",
          {{"input", S::scalar, "0", "the value to map (e.g. an elevation, slope or noise node)"},
           {"min", S::scalar, "0", "input value at t = 0"},
           {"max", S::scalar, "1", "input value at t = 1"},
           {"stops", S::stops, "[[0, 0], [1, 1]]", "[position, colour] pairs, positions ascending (t units)"},
           {"preset", S::string, "\"custom\"", "custom (use stops) | hypsometric | grey"},
           {"interpolation", S::string, "\"linear\"", "linear | constant (hard bands) | smooth (smoothstep)"}},
          compile_ramp};
}

}  // namespace nytr::pbs

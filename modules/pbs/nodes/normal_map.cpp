// The normal_map light-integration node: its manual and compile step.
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_normal_map(ClosureCompiler& c, const Node& n, const Color& weight,
                        const std::vector<WeightFactor>& factors) {
  c.perturb_normal(n, NormalPerturbation::Kind::normal_map, "color", 0.f, weight, factors);
}

}  // namespace

NodeSpec normal_map_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"normal_map",
          K::light_integration,
          S::closure,
          "Tilts the shading normal of its input by a tangent-space normal map (x along dP/du, y along dP/dv, "
          "z the interpolated normal; colour c means n = 2c - 1, so read the image with colorspace linear). "
          "The tilted normal is bent back where its mirror direction would fall below the geometric surface. "
          "A material has one shading frame: the node must cover all its light-integration nodes.",
          {{"input", S::closure, "", "the light-integration result to shade with the new normal"},
           {"color", S::color, "[0.5, 0.5, 1]", "tangent-space normal (an image_texture with colorspace linear)"},
           {"strength", S::scalar, "1", "scales the tilt (0: no effect; >= 0)"}},
          nullptr,
          compile_normal_map};
}

}  // namespace nytr::pbs

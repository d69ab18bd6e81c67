// The bump light-integration node: its manual and compile step.
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_bump(ClosureCompiler& c, const Node& n, const Color& weight, const std::vector<WeightFactor>& factors) {
  c.perturb_normal(n, NormalPerturbation::Kind::bump, "height", -1e30f, weight, factors);
}

}  // namespace

NodeSpec bump_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"bump",
          K::light_integration,
          S::closure,
          "Tilts the shading normal of its input as if the surface were displaced along it by height x strength "
          "(finite differences over the ray footprint in uv). Same one-frame rule as normal_map.",
          {{"input", S::closure, "", "the light-integration result to shade with the new normal"},
           {"height", S::scalar, "0", "height texture"},
           {"strength", S::scalar, "0.01", "height scale in scene units"}},
          nullptr,
          compile_bump};
}

}  // namespace nytr::pbs

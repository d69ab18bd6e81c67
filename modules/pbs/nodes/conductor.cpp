// The conductor light-integration node: its manual and compile step (a ClosureTerm::Kind::conductor term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: lobes/conductor.h).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/closure_params.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_conductor(ClosureCompiler& c, const Node& n, const Color& weight,
                       const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::conductor;
  conductor_ior(c, n, t);
  t.specular = c.slot(n, "color");
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec conductor_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"conductor",
          K::light_integration,
          S::closure,
          "A smooth metal: mirror reflection weighted by the Fresnel reflectance of a complex index of "
          "refraction eta + i k (per RGB channel). Specular lobe (lobes/conductor.h).",
          {{"preset", S::string, "\"gold\"",
            "gold | silver | copper | aluminium | perfect (F = 1, lossless) | custom (use eta and k)"},
           {"eta", S::color, "[0.2, 0.92, 1.1]", "real part of the IOR per channel (preset custom only)"},
           {"k", S::color, "[3.9, 2.45, 2.14]", "imaginary part (extinction) per channel (preset custom only)"},
           {"color", S::color, "1", "tint multiplying the reflectance (1 = physical)"}},
          nullptr,
          compile_conductor};
}

}  // namespace nytr::pbs

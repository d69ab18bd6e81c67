// The mirror light-integration node: its manual and compile step (a ClosureTerm::Kind::mirror term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: bsdf.h (MirrorLobe)).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_mirror(ClosureCompiler& c, const Node& n, const Color& weight, const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::mirror;
  t.color = c.slot(n, "color");
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec mirror_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"mirror", K::light_integration, S::closure, "A perfect mirror.", {{"color", S::color, "1", "reflectance"}},
          nullptr,  compile_mirror};
}

}  // namespace nytr::pbs

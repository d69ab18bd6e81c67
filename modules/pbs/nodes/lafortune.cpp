// The lafortune light-integration node: its manual and compile step (a ClosureTerm::Kind::lafortune term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: lobes/lafortune.h).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_lafortune(ClosureCompiler& c, const Node& n, const Color& weight,
                       const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::lafortune;
  t.color = c.slot(n, "diffuse");
  t.specular = c.slot(n, "specular");
  LafortuneTerms terms;
  for (const nlohmann::json& l : n.inputs.at("lobes").value) {
    float nn = l[3].get<float>();
    float rho = l.size() == 5 ? l[4].get<float>() : 1.f;
    terms.t[terms.count++] = {l[0].get<float>(), l[1].get<float>(), l[2].get<float>(), nn, rho * (nn + 2.f) * kInv2Pi};
  }
  t.lafortune = uint32_t(c.material().lafortune_terms.size());
  c.material().lafortune_terms.push_back(terms);
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec lafortune_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"lafortune",
          K::light_integration,
          S::closure,
          "The generalised cosine-lobe model of Lafortune et al. (1997): f = diffuse/pi + specular "
          "sum_j (n_j+2)/(2 pi) [Cx wo.x wi.x + Cy wo.y wi.y + Cz wo.z wi.z]^n_j (local frame). Reciprocal. "
          "Cx = Cy = -1, Cz = 1 is a Phong lobe; Cx = Cy > 0 retro-reflects; |Cx| < Cz is off-specular. "
          "Energy-conserving when diffuse + specular x (number of lobes) <= 1 and |C| <= 1 (lobes/lafortune.h).",
          {{"diffuse", S::color, "0.3", "diffuse reflectance"},
           {"specular", S::color, "0.5", "colour of the lobes (multiplies every lobe)"},
           {"lobes", S::lobes, "[[-1, -1, 1, 20]]",
            "1 to 4 lobes, each [Cx, Cy, Cz, n] or [Cx, Cy, Cz, n, rho] (rho: the lobe's weight, default 1; n >= 0)"}},
          nullptr,
          compile_lafortune};
}

}  // namespace nytr::pbs

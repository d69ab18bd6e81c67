// The built-in nodes. Each entry is the node's manual: what it computes and every parameter.
#include <sstream>

#include "core/error.h"
#include "pbs/node.h"

namespace nytr::pbs {

const char* to_string(NodeKind kind) {
  switch (kind) {
    case NodeKind::texture: return "texture";
    case NodeKind::light_integration: return "light-integration";
    default: return "effector";
  }
}
const char* to_string(SocketType type) {
  switch (type) {
    case SocketType::scalar: return "scalar";
    case SocketType::color: return "color";
    case SocketType::closure: return "light-integration";
    case SocketType::string: return "string";
    case SocketType::lobes: return "lobe list";
    default: return "boolean";
  }
}

const ParamSpec* NodeSpec::find_param(const std::string& name) const {
  for (const ParamSpec& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

namespace {

std::vector<NodeSpec> physical_node_specs() {
  using K = NodeKind;
  using S = SocketType;
  return {
      {"constant", K::texture, S::color, "A constant value: a number (grey) or [r, g, b].",
       {{"value", S::color, "", "the value"}}},
      {"image_texture", K::texture, S::color,
       "An image looked up at the surface uv (bilinear, repeating). uv (0,0) is the image's bottom-left "
       "corner, as in OBJ and glTF (v is flipped for glTF at import). 8- and 16-bit images are sRGB-encoded "
       "unless the file says otherwise; float images are linear.",
       {{"file", S::string, "", "image file (any format OpenImageIO reads); relative to the scene file"},
        {"colorspace", S::string, "\"auto\"", "auto | srgb | linear: how the file's values are encoded"},
        {"scale", S::color, "1", "multiplies the looked-up colour"}}},
      {"lambert", K::light_integration, S::closure, "Ideal diffuse reflection: f = color / pi.",
       {{"color", S::color, "0.8", "diffuse reflectance in [0, 1]"}}},
      {"phong", K::light_integration, S::closure,
       "The energy-conserving modified Phong model (Lafortune & Willems 1994): "
       "f = diffuse/pi + specular (n+2)/(2 pi) cos^n(alpha), alpha the angle to the mirror direction. "
       "Where diffuse + specular exceeds 1 in a channel, both are scaled down to sum to 1.",
       {{"diffuse", S::color, "0.5", "diffuse reflectance"},
        {"specular", S::color, "0.04", "specular reflectance"},
        {"exponent", S::scalar, "32", "Phong exponent n (>= 0); larger is shinier"}}},
      {"mirror", K::light_integration, S::closure, "A perfect mirror.",
       {{"color", S::color, "1", "reflectance"}}},
      {"dielectric", K::light_integration, S::closure,
       "A smooth dielectric interface (glass, water): exact Fresnel reflection and Snell refraction.",
       {{"ior", S::scalar, "1.5", "index of refraction of the inside relative to the outside (> 0)"},
        {"color", S::color, "1", "transmission tint"}}},
      {"conductor", K::light_integration, S::closure,
       "A smooth metal: mirror reflection weighted by the Fresnel reflectance of a complex index of "
       "refraction eta + i k (per RGB channel). Specular lobe (lobes/conductor.h).",
       {{"preset", S::string, "\"gold\"",
         "gold | silver | copper | aluminium | perfect (F = 1, lossless) | custom (use eta and k)"},
        {"eta", S::color, "[0.2, 0.92, 1.1]", "real part of the IOR per channel (preset custom only)"},
        {"k", S::color, "[3.9, 2.45, 2.14]", "imaginary part (extinction) per channel (preset custom only)"},
        {"color", S::color, "1", "tint multiplying the reflectance (1 = physical)"}}},
      {"rough_conductor", K::light_integration, S::closure,
       "A rough metal: GGX (Trowbridge-Reitz) microfacets with Smith height-correlated masking, "
       "Fresnel for a complex IOR, sampled by visible normals (Heitz 2018). Single scattering: with "
       "F = 1 the albedo is below 1 at high roughness (0.99 at alpha 0.1, 0.69 at 0.5, 0.31 at 1.0, normal "
       "incidence). Glossy lobe (lobes/microfacet.h).",
       {{"preset", S::string, "\"gold\"",
         "gold | silver | copper | aluminium | perfect (F = 1) | custom (use eta and k)"},
        {"eta", S::color, "[0.2, 0.92, 1.1]", "real part of the IOR per channel (preset custom only)"},
        {"k", S::color, "[3.9, 2.45, 2.14]", "imaginary part per channel (preset custom only)"},
        {"color", S::color, "1", "tint multiplying the reflectance"},
        {"roughness", S::scalar, "0.3", "perceptual roughness r in [0, 1]; alpha = r^2"},
        {"alpha", S::scalar, "-1", "GGX width alpha in [0, 1] directly (overrides roughness when >= 0)"}}},
      {"rough_dielectric", K::light_integration, S::closure,
       "Rough glass: GGX microfacets (Walter et al. 2007) with Fresnel reflection and refraction, "
       "sampled by visible normals. The light response omits the 1/eta^2 radiance scaling. Glossy "
       "reflection + transmission lobe (lobes/microfacet.h).",
       {{"ior", S::scalar, "1.5", "index of refraction of the inside relative to the outside (> 0)"},
        {"color", S::color, "1", "transmission tint"},
        {"roughness", S::scalar, "0.3", "perceptual roughness r in [0, 1]; alpha = r^2"},
        {"alpha", S::scalar, "-1", "GGX width alpha directly (overrides roughness when >= 0)"}}},
      {"lafortune", K::light_integration, S::closure,
       "The generalised cosine-lobe model of Lafortune et al. (1997): f = diffuse/pi + specular "
       "sum_j (n_j+2)/(2 pi) [Cx wo.x wi.x + Cy wo.y wi.y + Cz wo.z wi.z]^n_j (local frame). Reciprocal. "
       "Cx = Cy = -1, Cz = 1 is a Phong lobe; Cx = Cy > 0 retro-reflects; |Cx| < Cz is off-specular. "
       "Energy-conserving when diffuse + specular x (number of lobes) <= 1 and |C| <= 1 (lobes/lafortune.h).",
       {{"diffuse", S::color, "0.3", "diffuse reflectance"},
        {"specular", S::color, "0.5", "colour of the lobes (multiplies every lobe)"},
        {"lobes", S::lobes, "[[-1, -1, 1, 20]]",
         "1 to 4 lobes, each [Cx, Cy, Cz, n] or [Cx, Cy, Cz, n, rho] (rho: the lobe's weight, default 1; n >= 0)"}}},
      {"emission", K::light_integration, S::closure,
       "Emits radiance color x strength from the front face (counter-clockwise winding).",
       {{"color", S::color, "1", "emitted radiance (W sr^-1 m^-2 per unit strength)"},
        {"strength", S::scalar, "1", "multiplies color"},
        {"two_sided", S::boolean, "false", "emit from the back face too"}}},
      {"add", K::light_integration, S::closure, "The sum of two light-integration results.",
       {{"a", S::closure, "", "first term"}, {"b", S::closure, "", "second term"}}},
      {"mix", K::light_integration, S::closure, "Linear blend (1 - factor) a + factor b.",
       {{"a", S::closure, "", "result where factor = 0"},
        {"b", S::closure, "", "result where factor = 1"},
        {"factor", S::scalar, "0.5", "blend factor in [0, 1] (a texture gives a spatially varying blend)"}}},
  };
}

}  // namespace

const std::vector<NodeSpec>& node_specs() {
  static const std::vector<NodeSpec> specs = [] {
    std::vector<NodeSpec> all = physical_node_specs();
    for (NodeSpec& s : effector_node_specs()) all.push_back(std::move(s));
    return all;
  }();
  return specs;
}

const NodeSpec* find_node_spec(const std::string& type) {
  for (const NodeSpec& s : node_specs())
    if (s.type == type) return &s;
  return nullptr;
}

std::string node_type_list() {
  std::string s;
  for (const NodeSpec& spec : node_specs()) s += (s.empty() ? "" : ", ") + spec.type;
  return s;
}

std::string list_nodes_text() {
  std::ostringstream out;
  for (const NodeSpec& s : node_specs()) {
    std::string first = s.doc.substr(0, s.doc.find(". ") == std::string::npos ? s.doc.size() : s.doc.find(". ") + 1);
    out << s.type << std::string(s.type.size() < 16 ? 16 - s.type.size() : 1, ' ') << "[" << to_string(s.kind)
        << "] " << first << "\n";
  }
  return out.str();
}

std::string describe_node_text(const std::string& type) {
  const NodeSpec* s = find_node_spec(type);
  if (!s) throw UsageError("unknown node type '" + type + "'; valid types: " + node_type_list());
  std::ostringstream out;
  out << s->type << " (" << to_string(s->kind) << " node, output: " << to_string(s->output) << ")\n  " << s->doc
      << "\nParameters:\n";
  for (const ParamSpec& p : s->params) {
    out << "  " << p.name << " (" << to_string(p.type) << ", "
        << (p.default_json.empty() ? std::string("required") : "default " + p.default_json) << "): " << p.doc << "\n";
  }
  return out.str();
}

}  // namespace nytr::pbs

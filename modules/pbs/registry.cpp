// The built-in nodes. Each entry is the node's manual: what it computes and every parameter.
#include <cctype>
#include <sstream>

#include "core/error.h"
#include "pbs/node.h"

namespace nytr::pbs {

const char* to_string(NodeKind kind) {
  switch (kind) {
    case NodeKind::texture:
      return "texture";
    case NodeKind::light_integration:
      return "light-integration";
    default:
      return "effector";
  }
}
const char* to_string(SocketType type) {
  switch (type) {
    case SocketType::scalar:
      return "scalar";
    case SocketType::color:
      return "color";
    case SocketType::closure:
      return "light-integration";
    case SocketType::string:
      return "string";
    case SocketType::lobes:
      return "lobe list";
    case SocketType::stops:
      return "ramp stops";
    default:
      return "boolean";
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
      {"constant",
       K::texture,
       S::color,
       "A constant value: a number (grey) or [r, g, b].",
       {{"value", S::color, "", "the value"}}},
      {"image_texture",
       K::texture,
       S::color,
       "An image looked up through OpenImageIO's TextureSystem: mip-mapped (plain images get their mip "
       "levels built in memory, .tx files from maketx are used as they are) and filtered over the ray's "
       "footprint. uv (0,0) is the image's bottom-left corner, as in OBJ and glTF (v is flipped for glTF at "
       "import). 8- and 16-bit images are sRGB-encoded unless the file says otherwise; float images are "
       "linear; sRGB values are decoded after filtering. One-channel images give grey.",
       {{"file", S::string, "", "image file (any format OpenImageIO reads); relative to the scene file"},
        {"colorspace", S::string, "\"auto\"", "auto | srgb | linear: how the file's values are encoded"},
        {"wrap", S::string, "\"periodic\"", "periodic | clamp | black | mirror: outside [0, 1]"},
        {"interpolation", S::string, "\"smartcubic\"",
         "smartcubic (bicubic when magnified, else bilinear) | cubic | linear | closest: texel interpolation"},
        {"scale", S::color, "1", "multiplies the looked-up colour"},
        {"uv", S::color, "null", "lookup coordinates (x, y used); default: the surface uv"}}},
      {"checker",
       K::texture,
       S::color,
       "A checkerboard: color1 where floor(s x) + floor(s y) (+ floor(s z) in 3D) is even, color2 where odd; "
       "2D over uv, 3D over world or object position.",
       {{"color1", S::color, "0.8", "colour of the even cells"},
        {"color2", S::color, "0.2", "colour of the odd cells"},
        {"scale", S::scalar, "8", "cells per unit (per uv unit, or per scene unit in 3D)"},
        {"coordinates", S::string, "\"uv\"", "uv | world | object"}}},
      {"grid",
       K::texture,
       S::color,
       "Grid lines: line_color where the fractional part of s x or s y (and s z in 3D) lies within "
       "line_width / 2 of an integer, fill_color elsewhere.",
       {{"line_color", S::color, "0.1", "colour of the lines"},
        {"fill_color", S::color, "0.8", "colour between the lines"},
        {"scale", S::scalar, "8", "cells per unit"},
        {"line_width", S::scalar, "0.05", "line width as a fraction of a cell, in [0, 1]"},
        {"coordinates", S::string, "\"uv\"", "uv | world | object"}}},
      {"value_noise",
       K::texture,
       S::color,
       "Value noise in [0, 1] (grey): hashed values on the integer lattice of s p, interpolated with "
       "Perlin's quintic fade (C2 continuous). 3D; over uv, p = (u, v, 0).",
       {{"scale", S::scalar, "4", "lattice cells per unit"},
        {"coordinates", S::string, "\"uv\"", "uv | world | object"},
        {"seed", S::scalar, "0", "a different integer in [0, 65535] gives a different pattern"}}},
      {"fractal_noise",
       K::texture,
       S::color,
       "Fractal (fBm) noise in [0, 1] (grey): sum over octaves i of gain^i value_noise(lacunarity^i s p), "
       "divided by the sum of the weights; a fractional last octave fades in.",
       {{"scale", S::scalar, "4", "lattice cells per unit of the first octave"},
        {"octaves", S::scalar, "5", "number of octaves in [1, 16]"},
        {"lacunarity", S::scalar, "2", "frequency ratio of successive octaves, in [1, 8]"},
        {"gain", S::scalar, "0.5", "amplitude ratio of successive octaves, in [0, 1]"},
        {"coordinates", S::string, "\"uv\"", "uv | world | object"},
        {"seed", S::scalar, "0", "pattern seed, an integer in [0, 65535]"}}},
      {"blend",
       K::texture,
       S::color,
       "Linear blend of two textures: (1 - factor) a + factor b.",
       {{"a", S::color, "0", "value where factor = 0"},
        {"b", S::color, "1", "value where factor = 1"},
        {"factor", S::scalar, "0.5", "blend factor, clamped to [0, 1]"}}},
      {"math",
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
        {"to_max", S::color, "1", "remap: output for max"}}},
      {"ramp",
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
        {"interpolation", S::string, "\"linear\"", "linear | constant (hard bands) | smooth (smoothstep)"}}},
      {"separate",
       K::texture,
       S::color,
       "One channel of a colour, as grey: r, g, b, luminance (Rec.709) or average.",
       {{"input", S::color, "0", "the colour"}, {"channel", S::string, "\"r\"", "r | g | b | luminance | average"}}},
      {"uv", K::texture, S::color, "The surface uv as (u, v, 0).", {}},
      {"position",
       K::texture,
       S::color,
       "The shading point's position.",
       {{"space", S::string, "\"world\"", "world | object (the geometry file's own coordinates)"}}},
      {"normal",
       K::texture,
       S::color,
       "The shading normal, components in [-1, 1].",
       {{"space", S::string, "\"world\"", "world | object"}}},
      {"object_id",
       K::texture,
       S::color,
       "The object's id (its index in the EXR header's object list) as a number, or a random colour per object.",
       {{"output", S::string, "\"id\"", "id | random"},
        {"seed", S::scalar, "0", "random: a different integer in [0, 65535] gives other colours"}}},
      {"elevation",
       K::texture,
       S::color,
       "Height of the shading point: its coordinate along the up axis (heightmaps: metres above the datum).",
       {{"up", S::string, "\"z\"", "x | y | z: the up axis (heightmaps are z up; meshes usually y up)"},
        {"space", S::string, "\"object\"", "object | world"}}},
      {"slope",
       K::texture,
       S::color,
       "Steepness in degrees: 0 flat, 90 vertical (angle of the shading normal to up).",
       {{"up", S::string, "\"z\"", "x | y | z: the up axis"}, {"space", S::string, "\"object\"", "object | world"}}},
      {"aspect",
       K::texture,
       S::color,
       "The compass direction a slope faces (downhill), in degrees clockwise from north: 0 north, 90 east; "
       "0 on flat ground. z up: north +y, east +x (heightmaps); y up: north -z, east +x.",
       {{"up", S::string, "\"z\"", "y | z"}, {"space", S::string, "\"object\"", "object | world"}}},
      {"facing_ratio",
       K::texture,
       S::color,
       "|cos| of the angle between the shading normal and the direction to the viewer: 1 facing, 0 grazing.",
       {}},
      {"lambert",
       K::light_integration,
       S::closure,
       "Ideal diffuse reflection: f = color / pi.",
       {{"color", S::color, "0.8", "diffuse reflectance in [0, 1]"}}},
      {"phong",
       K::light_integration,
       S::closure,
       "The energy-conserving modified Phong model (Lafortune & Willems 1994): "
       "f = diffuse/pi + specular (n+2)/(2 pi) cos^n(alpha), alpha the angle to the mirror direction. "
       "Where diffuse + specular exceeds 1 in a channel, both are scaled down to sum to 1.",
       {{"diffuse", S::color, "0.5", "diffuse reflectance"},
        {"specular", S::color, "0.04", "specular reflectance"},
        {"exponent", S::scalar, "32", "Phong exponent n (>= 0); larger is shinier"}}},
      {"mirror", K::light_integration, S::closure, "A perfect mirror.", {{"color", S::color, "1", "reflectance"}}},
      {"dielectric",
       K::light_integration,
       S::closure,
       "A smooth dielectric interface (glass, water): exact Fresnel reflection and Snell refraction.",
       {{"ior", S::scalar, "1.5", "index of refraction of the inside relative to the outside (> 0)"},
        {"color", S::color, "1", "transmission tint"}}},
      {"conductor",
       K::light_integration,
       S::closure,
       "A smooth metal: mirror reflection weighted by the Fresnel reflectance of a complex index of "
       "refraction eta + i k (per RGB channel). Specular lobe (lobes/conductor.h).",
       {{"preset", S::string, "\"gold\"",
         "gold | silver | copper | aluminium | perfect (F = 1, lossless) | custom (use eta and k)"},
        {"eta", S::color, "[0.2, 0.92, 1.1]", "real part of the IOR per channel (preset custom only)"},
        {"k", S::color, "[3.9, 2.45, 2.14]", "imaginary part (extinction) per channel (preset custom only)"},
        {"color", S::color, "1", "tint multiplying the reflectance (1 = physical)"}}},
      {"rough_conductor",
       K::light_integration,
       S::closure,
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
      {"rough_dielectric",
       K::light_integration,
       S::closure,
       "Rough glass: GGX microfacets (Walter et al. 2007) with Fresnel reflection and refraction, "
       "sampled by visible normals. The light response omits the 1/eta^2 radiance scaling. Glossy "
       "reflection + transmission lobe (lobes/microfacet.h).",
       {{"ior", S::scalar, "1.5", "index of refraction of the inside relative to the outside (> 0)"},
        {"color", S::color, "1", "transmission tint"},
        {"roughness", S::scalar, "0.3", "perceptual roughness r in [0, 1]; alpha = r^2"},
        {"alpha", S::scalar, "-1", "GGX width alpha directly (overrides roughness when >= 0)"}}},
      {"lafortune",
       K::light_integration,
       S::closure,
       "The generalised cosine-lobe model of Lafortune et al. (1997): f = diffuse/pi + specular "
       "sum_j (n_j+2)/(2 pi) [Cx wo.x wi.x + Cy wo.y wi.y + Cz wo.z wi.z]^n_j (local frame). Reciprocal. "
       "Cx = Cy = -1, Cz = 1 is a Phong lobe; Cx = Cy > 0 retro-reflects; |Cx| < Cz is off-specular. "
       "Energy-conserving when diffuse + specular x (number of lobes) <= 1 and |C| <= 1 (lobes/lafortune.h).",
       {{"diffuse", S::color, "0.3", "diffuse reflectance"},
        {"specular", S::color, "0.5", "colour of the lobes (multiplies every lobe)"},
        {"lobes", S::lobes, "[[-1, -1, 1, 20]]",
         "1 to 4 lobes, each [Cx, Cy, Cz, n] or [Cx, Cy, Cz, n, rho] (rho: the lobe's weight, default 1; n >= 0)"}}},
      {"emission",
       K::light_integration,
       S::closure,
       "Emits radiance color x strength from the front face (counter-clockwise winding).",
       {{"color", S::color, "1", "emitted radiance (W sr^-1 m^-2 per unit strength)"},
        {"strength", S::scalar, "1", "multiplies color"},
        {"two_sided", S::boolean, "false", "emit from the back face too"}}},
      {"normal_map",
       K::light_integration,
       S::closure,
       "Tilts the shading normal of its input by a tangent-space normal map (x along dP/du, y along dP/dv, "
       "z the interpolated normal; colour c means n = 2c - 1, so read the image with colorspace linear). "
       "The tilted normal is bent back where its mirror direction would fall below the geometric surface. "
       "A material has one shading frame: the node must cover all its light-integration nodes.",
       {{"input", S::closure, "", "the light-integration result to shade with the new normal"},
        {"color", S::color, "[0.5, 0.5, 1]", "tangent-space normal (an image_texture with colorspace linear)"},
        {"strength", S::scalar, "1", "scales the tilt (0: no effect; >= 0)"}}},
      {"bump",
       K::light_integration,
       S::closure,
       "Tilts the shading normal of its input as if the surface were displaced along it by height x strength "
       "(finite differences over the ray footprint in uv). Same one-frame rule as normal_map.",
       {{"input", S::closure, "", "the light-integration result to shade with the new normal"},
        {"height", S::scalar, "0", "height texture"},
        {"strength", S::scalar, "0.01", "height scale in scene units"}}},
      {"add",
       K::light_integration,
       S::closure,
       "The sum of two light-integration results.",
       {{"a", S::closure, "", "first term"}, {"b", S::closure, "", "second term"}}},
      {"mix",
       K::light_integration,
       S::closure,
       "Linear blend (1 - factor) a + factor b.",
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

std::string first_sentence(const std::string& doc) {
  static const char* const abbreviations[] = {"al", "e.g", "i.e", "etc", "cf", "vs", "eq", "Eq", "Fig", "approx"};
  int depth = 0;
  for (size_t i = 0; i < doc.size(); ++i) {
    const char c = doc[i];
    if (c == '(' || c == '[' || c == '{') ++depth;
    if ((c == ')' || c == ']' || c == '}') && depth > 0) --depth;
    if (c != '.' || depth > 0 || i == 0 || doc[i - 1] == ' ') continue;
    if (i + 1 < doc.size()) {
      if (doc[i + 1] != ' ') continue;  // 0.5, e.g, file.png
      size_t j = i + 1;
      while (j < doc.size() && doc[j] == ' ') ++j;
      if (j < doc.size() && !(std::isupper(static_cast<unsigned char>(doc[j])) || doc[j] == '`')) continue;
    }
    size_t w = i;  // the word before the stop
    while (w > 0 && (std::isalpha(static_cast<unsigned char>(doc[w - 1])) || doc[w - 1] == '.')) --w;
    const std::string word = doc.substr(w, i - w);
    bool abbreviation = false;
    for (const char* a : abbreviations) abbreviation = abbreviation || word == a;
    if (!abbreviation) return doc.substr(0, i + 1);
  }
  return doc;
}

std::string list_nodes_text() {
  std::ostringstream out;
  for (const NodeSpec& s : node_specs()) {
    std::string first = first_sentence(s.doc);
    out << s.type << std::string(s.type.size() < 16 ? 16 - s.type.size() : 1, ' ') << "[" << to_string(s.kind) << "] "
        << first << "\n";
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

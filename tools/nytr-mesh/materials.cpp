// Source materials (MTL, glTF metallic-roughness) -> shade trees (docs/CONVENTIONS.md). The
// mappings are documented in mesh_lib.h.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "mesh_lib.h"

namespace nytr::mesh {
namespace {

using Json = nlohmann::ordered_json;

bool is_black(const Rgb& c) { return c[0] == 0 && c[1] == 0 && c[2] == 0; }
Json rgb(const Rgb& c) { return Json::array({c[0], c[1], c[2]}); }
Rgb scaled(const Rgb& c, double s) { return {c[0] * s, c[1] * s, c[2] * s}; }

Json texture_node(const std::string& file, const char* colorspace) {
  return Json{{"type", "image_texture"}, {"file", file}, {"colorspace", colorspace}};
}

std::string tree(const Json& nodes, const std::string& output) {
  return Json{{"nodes", nodes}, {"output", output}}.dump();
}

// Adds the emission (if any) to the BSDF node "bsdf" and returns the finished tree.
std::string finish(Json& nodes, bool reflects, const Rgb& emission, double strength) {
  if (is_black(emission) || strength == 0) return tree(nodes, "bsdf");
  Json e{{"type", "emission"}, {"color", rgb(emission)}, {"strength", strength}};
  if (!reflects) return tree(Json{{"emission", e}}, "emission");
  nodes["emission"] = e;
  nodes["surface"] = Json{{"type", "add"}, {"a", "bsdf"}, {"b", "emission"}};
  return tree(nodes, "surface");
}

// Phong exponent of the same lobe width as a GGX lobe of the given roughness (Walter et al. 2007,
// the Beckmann-Phong correspondence exponent = 2/alpha^2 - 2, with alpha = roughness^2).
double phong_exponent(double roughness) {
  double alpha = roughness * roughness;
  if (alpha <= 0) return 1e4;
  return std::clamp(2.0 / (alpha * alpha) - 2.0, 1.0, 1e4);
}

}  // namespace

std::string mtl_shade_tree(const MtlMaterial& m) {
  const int illum = m.illum.value_or(2);
  Json nodes = Json::object();
  bool reflects = true;
  const Rgb ks = m.ks.value_or(Rgb{0, 0, 0});
  if (illum == 3 || illum == 5 || illum == 8) {
    nodes["bsdf"] = Json{{"type", "mirror"}, {"color", rgb(is_black(ks) ? Rgb{1, 1, 1} : ks)}};
  } else if (illum == 4 || illum == 6 || illum == 7 || illum == 9 || (m.ni && m.d && *m.d < 1)) {
    nodes["bsdf"] = Json{{"type", "dielectric"}, {"ior", m.ni.value_or(1.5)}, {"color", rgb(m.tf.value_or(Rgb{1, 1, 1}))}};
  } else {
    const Rgb kd = m.kd.value_or(Rgb{0.8, 0.8, 0.8});
    Json diffuse = rgb(kd);
    if (!m.map_kd.empty()) {
      nodes["diffuse_texture"] = texture_node(m.map_kd, "auto");
      diffuse = "diffuse_texture";
    }
    const bool specular = illum != 0 && illum != 1 && !is_black(ks) && m.ns.value_or(0) > 0;
    if (specular)
      nodes["bsdf"] = Json{{"type", "phong"}, {"diffuse", diffuse}, {"specular", rgb(ks)}, {"exponent", *m.ns}};
    else
      nodes["bsdf"] = Json{{"type", "lambert"}, {"color", diffuse}};
    reflects = specular || !m.map_kd.empty() || !is_black(kd);
  }
  return finish(nodes, reflects, m.ke.value_or(Rgb{0, 0, 0}), 1.0);
}

std::string gltf_shade_tree(const PbrMaterial& m) {
  Json nodes = Json::object();
  Json base = rgb(m.base_color);
  const bool textured = !m.base_color_texture.empty();
  if (textured) {
    nodes["base_color"] = texture_node(m.base_color_texture, "srgb");
    base = "base_color";
  }
  const double exponent = phong_exponent(m.roughness);
  bool reflects = true;
  if (m.metallic >= 0.5) {
    if (m.roughness < 0.1)
      nodes["bsdf"] = Json{{"type", "mirror"}, {"color", base}};
    else
      nodes["bsdf"] = Json{{"type", "phong"}, {"diffuse", rgb({0, 0, 0})}, {"specular", base}, {"exponent", exponent}};
    reflects = textured || !is_black(m.base_color);
  } else if (m.roughness >= 0.5) {
    nodes["bsdf"] = Json{{"type", "lambert"}, {"color", base}};
    reflects = textured || !is_black(m.base_color);
  } else {
    // The 4% Fresnel reflectance of a dielectric at normal incidence goes to the specular lobe.
    Json diffuse = textured ? Json("base_color") : rgb(scaled(m.base_color, 0.96));
    nodes["bsdf"] = Json{{"type", "phong"}, {"diffuse", diffuse}, {"specular", rgb({0.04, 0.04, 0.04})}, {"exponent", exponent}};
  }
  return finish(nodes, reflects, m.emissive, m.emissive_strength);
}

std::string default_shade_tree() {
  return tree(Json{{"bsdf", Json{{"type", "lambert"}, {"color", rgb({0.8, 0.8, 0.8})}}}}, "bsdf");
}

}  // namespace nytr::mesh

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

// Puts a normal_map or bump node over "bsdf" (renaming the BSDF to "base_bsdf").
void perturb(Json& nodes, const std::string& normal_map, double normal_strength, const std::string& bump,
             double bump_strength) {
  if (normal_map.empty() && bump.empty()) return;
  nodes["base_bsdf"] = nodes["bsdf"];
  if (!normal_map.empty()) {
    nodes["normal_texture"] = texture_node(normal_map, "linear");
    nodes["bsdf"] = Json{
        {"type", "normal_map"}, {"input", "base_bsdf"}, {"color", "normal_texture"}, {"strength", normal_strength}};
  } else {
    nodes["bump_texture"] = texture_node(bump, "linear");
    nodes["bump_height"] = Json{{"type", "separate"}, {"input", "bump_texture"}, {"channel", "r"}};
    nodes["bsdf"] =
        Json{{"type", "bump"}, {"input", "base_bsdf"}, {"height", "bump_height"}, {"strength", bump_strength}};
  }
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
    nodes["bsdf"] =
        Json{{"type", "dielectric"}, {"ior", m.ni.value_or(1.5)}, {"color", rgb(m.tf.value_or(Rgb{1, 1, 1}))}};
  } else {
    const Rgb kd = m.kd.value_or(Rgb{0.8, 0.8, 0.8});
    Json diffuse = rgb(kd);
    if (!m.map_kd.empty()) {
      nodes["diffuse_texture"] = texture_node(m.map_kd, "auto");
      diffuse = "diffuse_texture";
    }
    const bool spec_map = !m.map_ks.empty() && illum != 0 && illum != 1;
    const bool specular = illum != 0 && illum != 1 && ((!is_black(ks) && m.ns.value_or(0) > 0) || spec_map);
    Json spec = rgb(ks);
    if (spec_map) {
      Json tex = texture_node(m.map_ks, "auto");
      tex["scale"] = rgb(m.ks.value_or(Rgb{1, 1, 1}));
      nodes["specular_texture"] = tex;
      spec = "specular_texture";
    }
    if (specular)
      nodes["bsdf"] =
          Json{{"type", "phong"}, {"diffuse", diffuse}, {"specular", spec}, {"exponent", m.ns.value_or(32)}};
    else
      nodes["bsdf"] = Json{{"type", "lambert"}, {"color", diffuse}};
    reflects = specular || !m.map_kd.empty() || !is_black(kd);
  }
  if (reflects) perturb(nodes, m.norm, 1.0, m.bump, 0.01 * m.bump_multiplier);
  return finish(nodes, reflects, m.ke.value_or(Rgb{0, 0, 0}), 1.0);
}

std::string gltf_shade_tree(const PbrMaterial& m) {
  Json nodes = Json::object();
  Json base = rgb(m.base_color);
  const bool textured = !m.base_color_texture.empty();
  if (textured) {
    Json tex = texture_node(m.base_color_texture, "srgb");
    if (m.base_color != Rgb{1, 1, 1}) tex["scale"] = rgb(m.base_color);
    nodes["base_color"] = tex;
    base = "base_color";
  }
  Json rough = m.roughness, metal = m.metallic;
  const bool mr_map = !m.metallic_roughness_texture.empty();
  if (mr_map) {
    nodes["metallic_roughness"] = texture_node(m.metallic_roughness_texture, "linear");
    nodes["roughness_map"] = Json{{"type", "separate"}, {"input", "metallic_roughness"}, {"channel", "g"}};
    nodes["metallic_map"] = Json{{"type", "separate"}, {"input", "metallic_roughness"}, {"channel", "b"}};
    nodes["roughness"] = Json{{"type", "math"}, {"operation", "multiply"}, {"a", "roughness_map"}, {"b", m.roughness}};
    nodes["metallic"] = Json{{"type", "math"}, {"operation", "multiply"}, {"a", "metallic_map"}, {"b", m.metallic}};
    rough = "roughness";
    metal = "metallic";
  }
  const bool metal_only = !mr_map && m.metallic >= 1;
  const bool dielectric_only = !mr_map && m.metallic <= 0;
  if (!dielectric_only)
    nodes["metal"] = Json{{"type", "rough_conductor"}, {"preset", "perfect"}, {"color", base}, {"roughness", rough}};
  if (!metal_only) {
    Json diffuse = textured ? Json("diffuse_color") : rgb(scaled(m.base_color, 0.96));
    if (textured)
      nodes["diffuse_color"] = Json{{"type", "math"}, {"operation", "multiply"}, {"a", "base_color"}, {"b", 0.96}};
    nodes["diffuse"] = Json{{"type", "lambert"}, {"color", diffuse}};
    nodes["coat"] =
        Json{{"type", "rough_conductor"}, {"preset", "custom"}, {"eta", 1.5}, {"k", 0}, {"roughness", rough}};
    nodes["dielectric"] = Json{{"type", "add"}, {"a", "diffuse"}, {"b", "coat"}};
  }
  if (metal_only)
    nodes["bsdf"] = nodes["metal"], nodes.erase("metal");
  else if (dielectric_only)
    nodes["bsdf"] = nodes["dielectric"], nodes.erase("dielectric");
  else
    nodes["bsdf"] = Json{{"type", "mix"}, {"a", "dielectric"}, {"b", "metal"}, {"factor", metal}};
  perturb(nodes, m.normal_texture, m.normal_scale, "", 0);
  const bool reflects = textured || !is_black(m.base_color) || !metal_only;
  return finish(nodes, reflects, m.emissive, m.emissive_strength);
}

std::string default_shade_tree() {
  return tree(Json{{"bsdf", Json{{"type", "lambert"}, {"color", rgb({0.8, 0.8, 0.8})}}}}, "bsdf");
}

}  // namespace nytr::mesh

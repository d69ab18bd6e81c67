#include "effector/effects.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <set>

#include "core/error.h"
#include "effector/effect_compiler.h"
#include "effector/nodes/nodes.h"
#include "pbs/graph.h"

namespace nytr::effector {

// ---- the definitions (registry_effector.cpp states them) ----------------------------------------

namespace {
float clamp01(float x) { return std::clamp(x, 0.f, 1.f); }
float smoothstep(float e0, float e1, float x) {
  if (!(e1 > e0)) return x >= e1 ? 1.f : 0.f;
  float t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3.f - 2.f * t);
}
Color mix(const Color& a, const Color& b, float t) { return a * (1.f - t) + b * t; }
}  // namespace

float toon_level(float t, int bands, float softness) {
  float x = t * float(bands), q = 0.f;
  for (int k = 1; k < bands; ++k) q += smoothstep(float(k) - 0.5f * softness, float(k) + 0.5f * softness, x);
  return q;
}

Color toon_ramp(const Color& p, const Color& albedo, const ToonParams& tp) {
  Color base = luminance(albedo) > 0.f ? albedo : Color(1.f);
  float t = clamp01(luminance(p) / (luminance(base) * tp.range));
  if (tp.bands <= 1) return base * tp.range * tp.light;
  float q = toon_level(t, tp.bands, tp.softness);
  return base * tp.range * mix(tp.dark, tp.light, q / float(tp.bands - 1));
}

Color posterize(const Color& p, int levels, float range) {
  Color out;
  for (int c = 0; c < 3; ++c)
    out[c] = range * std::round(clamp01(p[c] / range) * float(levels - 1)) / float(levels - 1);
  return out;
}

Color shadow_emphasis(const Color& p, float s, const Color& color, float strength) {
  return p * mix(Color(1.f), color, strength * s);
}

Color rim_light(const Vec3& N, const Vec3& wo, const Color& color, float width, float intensity) {
  float f = 1.f - std::abs(glm::dot(N, wo));
  return color * intensity * smoothstep(1.f - width, 1.f, f);
}

Color tint(const Color& p, const Color& color, float amount) {
  float y = luminance(color);
  if (!(y > 0.f)) return p;
  return mix(p, luminance(p) * color / y, amount);
}

Color multiply(const Color& p, const Color& color, float amount) { return mix(p, p * color, amount); }

Color screen(const Color& p, const Color& color, float amount) { return mix(p, p + color - p * color, amount); }

Color overlay(const Color& p, const Color& c, float amount) {
  Color o;
  for (int i = 0; i < 3; ++i) o[i] = p[i] < 0.5f ? 2.f * p[i] * c[i] : 1.f - 2.f * (1.f - p[i]) * (1.f - c[i]);
  return mix(p, o, amount);
}

float darkness(const Color& p, float range) { return 1.f - clamp01(luminance(p) / range); }

namespace {
// Distance from s to the nearest multiple of `period`.
float to_nearest(float s, float period) { return std::abs(s - period * std::round(s / period)); }
// Film coordinates with y up, so angles turn counter-clockwise on the image.
Vec2 rotate_film(Vec2 film, float angle_degrees) {
  float a = glm::radians(angle_degrees), c = std::cos(a), s = std::sin(a);
  float x = film.x, y = -film.y;
  return Vec2(c * x + s * y, -s * x + c * y);
}
}  // namespace

float hatching_ink(Vec2 film, float d, float spacing, float angle_degrees, bool cross) {
  // Lines along direction `angle`: the distance across them is the rotated y coordinate.
  float w1 = cross ? std::min(d, 0.5f) * spacing : d * spacing;
  float across1 = rotate_film(film, angle_degrees).y;
  if (to_nearest(across1, spacing) < 0.5f * w1) return 1.f;
  if (cross) {
    float w2 = std::max(0.f, d - 0.5f) * spacing;
    float across2 = rotate_film(film, angle_degrees + 90.f).y;
    if (to_nearest(across2, spacing) < 0.5f * w2) return 1.f;
  }
  return 0.f;
}

float halftone_ink(Vec2 film, float d, float cell, float angle_degrees) {
  Vec2 q = rotate_film(film, angle_degrees);
  // Cell centres at (i + 1/2) cell.
  Vec2 off(to_nearest(q.x - 0.5f * cell, cell), to_nearest(q.y - 0.5f * cell, cell));
  float r = cell * std::sqrt(std::max(0.f, d) / kPi);
  return glm::length(off) < r ? 1.f : 0.f;
}

// ---- evaluation ----------------------------------------------------------------------------------

namespace {
constexpr size_t kMaxEffectNodes = 32;
}

bool EffectProgram::screen_space() const {
  for (const EffectNode& n : nodes)
    if (n.type == EffectType::hatching || n.type == EffectType::halftone) return true;
  return false;
}

namespace {
// What an effect node hands on is light: a NaN, an infinity or a negative channel (a texture of -10
// into multiply, screen of 1e38 values) becomes 0, so the effected image stays finite and >= 0.
Color as_light(const Color& c) {
  auto f = [](float v) { return std::isfinite(v) && v > 0.f ? v : 0.f; };
  return Color(f(c.x), f(c.y), f(c.z));
}
}  // namespace

Color EffectProgram::evaluate(const LightBreakdown* light, const EffectPoint& pt) const {
  if (nodes.empty()) return light[0].total();
  pbs::TextureProgram::Registers regs;
  if (!textures.empty()) textures.run(pt.sp, regs);
  auto color = [&](const pbs::TexSlot& s, const pbs::ShadingPoint&) { return pbs::TextureProgram::get(s, regs); };
  std::array<Color, kMaxEffectNodes> result;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const EffectNode& n = nodes[i];
    Color in = n.input_node >= 0 ? result[size_t(n.input_node)] : light[size_t(n.input_root)].total();
    const LightBreakdown& L = light[size_t(n.light_root)];
    Color p = n.component.select(in, L), e(0.f);
    switch (n.type) {
      case EffectType::toon_ramp:
        e = toon_ramp(p, L.albedo, n.toon);
        break;
      case EffectType::posterize:
        e = posterize(p, n.levels, n.range);
        break;
      case EffectType::shadow_emphasis:
        e = shadow_emphasis(p, L.shadow_term(), color(n.color, pt.sp), n.a);
        break;
      case EffectType::indirect_boost:
        e = n.a * color(n.color, pt.sp) * p;
        break;
      case EffectType::rim:
        // Additive: the rim light comes on top of the whole input.
        result[i] = as_light(in + rim_light(pt.sp.N, pt.wo, color(n.color, pt.sp), n.a, n.b));
        continue;
      case EffectType::tint:
        e = tint(p, color(n.color, pt.sp), n.a);
        break;
      case EffectType::multiply:
        e = multiply(p, color(n.color, pt.sp), n.a);
        break;
      case EffectType::screen:
        e = screen(p, color(n.color, pt.sp), n.a);
        break;
      case EffectType::overlay:
        e = overlay(p, color(n.color, pt.sp), n.a);
        break;
      case EffectType::hatching:
        e = mix(p, color(n.color, pt.sp), hatching_ink(pt.film, darkness(p, n.range), n.a, n.b, n.cross));
        break;
      case EffectType::halftone:
        e = mix(p, color(n.color, pt.sp), halftone_ink(pt.film, darkness(p, n.range), n.a, n.b));
        break;
    }
    result[i] = as_light(in - p + e);
  }
  return result[nodes.size() - 1];
}

EffectProgram EffectProgram::plain(const pbs::CompiledMaterial& material) {
  EffectProgram p;
  p.material = material.name;
  p.roots.push_back(std::shared_ptr<const pbs::CompiledMaterial>(&material, [](const pbs::CompiledMaterial*) {}));
  p.root_names.push_back("");
  return p;
}

// ---- compilation ---------------------------------------------------------------------------------

namespace {

using json = nlohmann::json;

#define NYTR_EFFECT_ENTRY(name) {#name, compile_##name},
const std::map<std::string, EffectCompileFn> kEffectNodes = {NYTR_EFFECT_NODES(NYTR_EFFECT_ENTRY)};
#undef NYTR_EFFECT_ENTRY

}  // namespace

EffectCompileFn effect_compile_fn(const std::string& type) {
  auto it = kEffectNodes.find(type);
  return it == kEffectNodes.end() ? nullptr : it->second;
}

std::pair<bool, int> EffectCompiler::visit(const std::string& name) {
  if (auto it = done_.find(name); it != done_.end()) return it->second;
  const pbs::Node& n = g_.nodes.at(name);
  if (n.spec->kind == pbs::NodeKind::light_integration) {
    check_physical(name);
    pbs::Graph sub = g_;
    sub.output = name;
    if (p_.roots.size() >= EffectProgram::kMaxRoots)
      throw fail(name, "",
                 "too many light-integration nodes read by effect nodes in one material (at most " +
                     std::to_string(EffectProgram::kMaxRoots) + ")");
    p_.roots.push_back(std::make_shared<pbs::CompiledMaterial>(pbs::compile(sub, files_)));
    p_.root_names.push_back(name);
    return done_[name] = {true, int(p_.roots.size() - 1)};
  }
  const std::string& type = n.spec->type;
  if (type == "outline")
    throw fail(name, "",
               "an outline is image space and must be the material's output ('" + name + "' feeds another node)");
  auto input = visit(n.inputs.at("input").node);
  EffectNode e;
  e.name = name;
  if (input.first) {
    e.input_root = input.second;
    e.light_root = input.second;
  } else {
    e.input_node = input.second;
    e.light_root = p_.nodes[size_t(input.second)].light_root;
  }
  if (n.spec->find_param("component")) e.component = component(n);
  EffectCompileFn compile = effect_compile_fn(type);
  if (!compile) throw fail(name, "type", "node type '" + type + "' is not evaluated by the effector");
  compile(*this, n, e);
  if (p_.nodes.size() >= kMaxEffectNodes)
    throw fail(name, "", "too many effect nodes in one material (at most " + std::to_string(kMaxEffectNodes) + ")");
  p_.nodes.push_back(std::move(e));
  return done_[name] = {false, int(p_.nodes.size() - 1)};
}

void EffectCompiler::run() {
  const pbs::Node& out = g_.nodes.at(g_.output);
  std::string top = g_.output;
  if (out.spec->type == "outline") {
    OutlineParams o;
    o.width = scalar(out, "width", 0.f, 32.f, true);
    o.color = constant_color(out, "color");
    o.depth = scalar(out, "depth", -1e30f, 1e30f);
    o.normal_degrees = scalar(out, "normal", 0.f, 1e6f);
    o.ids = out.inputs.at("ids").value.get<bool>();
    p_.outline = o;
    top = out.inputs.at("input").node;
  }
  visit(top);
}

EffectProgram compile_effects(const pbs::Graph& graph, const std::vector<std::string>& light_groups,
                              pbs::TextureFiles& files) {
  EffectProgram p;
  p.material = graph.material_name;
  EffectCompiler(graph, light_groups, files, p).run();
  return p;
}

nlohmann::json physical_tree(const pbs::Graph& graph, const nlohmann::json& tree) {
  // Every effect node has one light input, so the chain below the output ends in one root.
  std::string root = graph.output;
  while (graph.nodes.at(root).spec->kind == pbs::NodeKind::effector)
    root = graph.nodes.at(root).inputs.at("input").node;
  std::set<std::string> keep;
  std::function<void(const std::string&)> walk = [&](const std::string& name) {
    if (!keep.insert(name).second) return;
    for (const auto& [param, in] : graph.nodes.at(name).inputs)
      if (in.connected) walk(in.node);
  };
  walk(root);
  json out;
  out["nodes"] = json::object();
  for (const std::string& name : keep) out["nodes"][name] = tree.at("nodes").at(name);
  out["output"] = root;
  return out;
}

}  // namespace nytr::effector

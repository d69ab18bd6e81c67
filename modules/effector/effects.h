// effector/effects.h — effect nodes compiled for evaluation, and the formulas they compute.
//
// The formulas are the definitions in the node registry (modules/pbs/registry_effector.cpp), one
// free function each so that tests check them on constructed inputs. An EffectProgram is one
// material's effector part: its light-integration roots (compiled by the physical half, pbs), and
// its effect nodes in evaluation order. Per-point effects run at every shading point; the outline
// is image space (effector/outline.h) and is kept aside as the material's OutlineParams.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"
#include "effector/breakdown.h"
#include "pbs/material.h"

namespace nytr::pbs {
struct Graph;
class TextureFiles;
}  // namespace nytr::pbs

namespace nytr::effector {

// ---- the definitions ----------------------------------------------------------------------------

struct ToonParams {
  int bands = 3;
  Color dark{0.1f}, light{1.f};
  float softness = 0.f, range = 1.f;
};
// Band level q in [0, bands - 1] of lightness t (already clamped to [0, 1]).
float toon_level(float t, int bands, float softness);
Color toon_ramp(const Color& p, const Color& albedo, const ToonParams& params);
Color posterize(const Color& p, int levels, float range);
Color shadow_emphasis(const Color& p, float shadow_term, const Color& color, float strength);
// Additive rim light for shading normal N and direction to the viewer wo (unit vectors).
Color rim_light(const Vec3& N, const Vec3& wo, const Color& color, float width, float intensity);
Color tint(const Color& p, const Color& color, float amount);
Color multiply(const Color& p, const Color& color, float amount);
Color screen(const Color& p, const Color& color, float amount);
Color overlay(const Color& p, const Color& color, float amount);
// Ink coverage (0 or 1) at film position `film` (pixels) for darkness d in [0, 1].
float hatching_ink(Vec2 film, float darkness, float spacing, float angle_degrees, bool cross);
float halftone_ink(Vec2 film, float darkness, float cell, float angle_degrees);
// 1 - clamp01(Y(p) / range).
float darkness(const Color& p, float range);

// ---- compiled form ------------------------------------------------------------------------------

enum class EffectType : uint8_t {
  toon_ramp,
  posterize,
  shadow_emphasis,
  indirect_boost,
  rim,
  tint,
  multiply,
  screen,
  overlay,
  hatching,
  halftone
};

struct EffectNode {
  std::string name;
  EffectType type = EffectType::tint;
  int input_node = -1;  // index of an earlier EffectNode, or
  int input_root = -1;  // index into EffectProgram::roots
  int light_root = 0;   // the root at the end of the input chain: where parts other than total come from
  Component component;
  pbs::TexSlot color;  // a constant or a register of EffectProgram::textures
  ToonParams toon;
  int levels = 4;
  float a = 1.f, b = 1.f, range = 1.f;  // per type: factor/strength/amount/width/spacing/cell, intensity/angle
  bool cross = true;
};

struct OutlineParams {
  float width = 1.5f;
  Color color{0.f};
  float depth = 0.05f, normal_degrees = 50.f;
  bool ids = true;
};

// What an effect sees of the point besides the light: geometry, and the film position of the camera
// sample (screen-space effects; points seen in mirrors keep their camera sample's position).
struct EffectPoint {
  pbs::ShadingPoint sp;
  Vec3 wo{0.f, 0.f, 1.f};  // towards the viewer
  Vec2 film{0.f};
};

class EffectProgram {
 public:
  std::string material;
  // The light-integration nodes the effect nodes read (for a material without effect nodes: its
  // own compiled material, and no nodes). roots[0] is the one the world's material compiles.
  std::vector<std::shared_ptr<const pbs::CompiledMaterial>> roots;
  std::vector<std::string> root_names;
  std::vector<EffectNode> nodes;  // evaluation order; the last is the output (empty: roots[0] is)
  // The texture nodes effect parameters read, compiled by the physical half's texture compiler.
  pbs::TextureProgram textures;
  std::optional<OutlineParams> outline;

  bool has_effects() const { return !nodes.empty() || outline.has_value(); }
  // Whether a node reads the film position (hatching, halftone): only then does the result vary
  // inside a pixel with everything else fixed.
  bool screen_space() const;
  // At most this many roots (every effect node has one light input, so today there is one).
  static constexpr size_t kMaxRoots = 4;
  // The per-point result from the breakdowns of the roots (light[i] belongs to roots[i]).
  Color evaluate(const LightBreakdown* light, const EffectPoint& point) const;
  Color evaluate(const std::vector<LightBreakdown>& light, const EffectPoint& point) const {
    return evaluate(light.data(), point);
  }
  // A program without effect nodes over a material the world owns (it must outlive the program).
  static EffectProgram plain(const pbs::CompiledMaterial& material);
};

// The effector part of a validated graph whose output is an effector node. Checks what the graph
// validator cannot know: effect results fed into light-integration nodes, outline placement,
// parameter ranges, components (against the scene's light groups). Throws InputError naming the
// file and JSON path.
EffectProgram compile_effects(const pbs::Graph& graph, const std::vector<std::string>& light_groups,
                              pbs::TextureFiles& files);

// The nodes of `tree` the physical part needs for the graph's first root (the light-integration
// node the world compiles for this material), with that root as output: what build_world gets.
nlohmann::json physical_tree(const pbs::Graph& graph, const nlohmann::json& tree);

}  // namespace nytr::effector

// effector/breakdown.h — the light breakdown: what effect nodes read about the light at a point.
//
// This record is the interface between the effector and whoever computes light (README.md):
//   * path A: the Whitted tracer (effector/whitted.h) fills it at every shading point it shades;
//   * path C, live: the physical modules fill it at the effector's shading points (polatsk tasks);
//   * path C, cached: it is read per pixel from the channels nytr-render writes (README.md lists
//     the channel of every field).
// Effect nodes never see where it came from. All values are linear Rec.709 radiance towards the
// viewer (W sr^-1 m^-2), except `albedo` (a reflectance).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::effector {

// Light groups a breakdown can carry; a scene with more is refused when an effect reads groups.
inline constexpr int kMaxLightGroups = 16;

struct LightBreakdown {
  // Four disjoint parts: light scattered once (direct) or more (indirect) by the diffuse or the
  // specular (glossy, mirror, glass) lobes of the light-integration node; plus its emission.
  Color direct_diffuse{0.f}, direct_specular{0.f};
  Color indirect_diffuse{0.f}, indirect_specular{0.f};
  Color emission{0.f};
  // Direct light as if every shadow ray were unoccluded (>= direct): the shadow term's reference.
  Color unshadowed_direct{0.f};
  // Diffuse reflectance of the light-integration node (its view response), for toon ramps.
  Color albedo{0.f};
  // The total split by light group (the groups sum to total()); group_count of them are valid.
  int group_count = 0;
  std::array<Color, kMaxLightGroups> group{};

  Color direct() const { return direct_diffuse + direct_specular; }
  Color indirect() const { return indirect_diffuse + indirect_specular; }
  Color diffuse() const { return direct_diffuse + indirect_diffuse; }
  Color specular() const { return direct_specular + indirect_specular; }
  Color total() const { return direct() + indirect() + emission; }
  // 1 - Y(direct) / Y(unshadowed direct): the fraction of direct light blocked; 0 without any.
  float shadow_term() const;
  // this += w * other, field by field (groups included; group_count becomes the larger).
  void add_scaled(const LightBreakdown& other, const Color& w);
};

// Which part of a breakdown an effect node reads (its `component` parameter).
struct Component {
  enum class Kind : uint8_t {
    total,
    direct,
    indirect,
    diffuse,
    specular,
    direct_diffuse,
    direct_specular,
    indirect_diffuse,
    indirect_specular,
    emission,
    group
  } kind = Kind::total;
  int group = -1;  // Kind::group: index into the scene's light-group names

  // Parses "total", ..., "group:NAME" against the scene's light groups; returns false and sets
  // `error` (naming the valid values) on anything else.
  static bool parse(const std::string& text, const std::vector<std::string>& group_names, Component* out,
                    std::string* error);
  // The selected part. `input` is the result of the node's input (what `total` selects); the other
  // parts come from `light`, the breakdown of the light-integration node beneath.
  Color select(const Color& input, const LightBreakdown& light) const;
};

// "total, direct, ..., group:NAME" for messages.
std::string component_names();

}  // namespace nytr::effector

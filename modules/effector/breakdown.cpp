#include "effector/breakdown.h"

#include <algorithm>

namespace nytr::effector {

float LightBreakdown::shadow_term() const {
  float unshadowed = luminance(unshadowed_direct);
  if (!(unshadowed > 0.f)) return 0.f;
  return std::clamp(1.f - luminance(direct()) / unshadowed, 0.f, 1.f);
}

void LightBreakdown::add_scaled(const LightBreakdown& o, const Color& w) {
  direct_diffuse += w * o.direct_diffuse;
  direct_specular += w * o.direct_specular;
  indirect_diffuse += w * o.indirect_diffuse;
  indirect_specular += w * o.indirect_specular;
  emission += w * o.emission;
  unshadowed_direct += w * o.unshadowed_direct;
  albedo += w * o.albedo;
  group_count = std::max(group_count, o.group_count);
  for (int g = 0; g < o.group_count; ++g) group[size_t(g)] += w * o.group[size_t(g)];
}

namespace {

struct Named {
  const char* name;
  Component::Kind kind;
};
constexpr Named kNames[] = {
    {"total", Component::Kind::total},
    {"direct", Component::Kind::direct},
    {"indirect", Component::Kind::indirect},
    {"diffuse", Component::Kind::diffuse},
    {"specular", Component::Kind::specular},
    {"direct_diffuse", Component::Kind::direct_diffuse},
    {"direct_specular", Component::Kind::direct_specular},
    {"indirect_diffuse", Component::Kind::indirect_diffuse},
    {"indirect_specular", Component::Kind::indirect_specular},
    {"emission", Component::Kind::emission},
};

}  // namespace

std::string component_names() {
  std::string s;
  for (const Named& n : kNames) s += std::string(n.name) + ", ";
  return s + "group:NAME";
}

bool Component::parse(const std::string& text, const std::vector<std::string>& group_names, Component* out,
                      std::string* error) {
  for (const Named& n : kNames)
    if (text == n.name) {
      *out = Component{n.kind, -1};
      return true;
    }
  if (text.rfind("group:", 0) == 0) {
    std::string name = text.substr(6);
    for (size_t g = 0; g < group_names.size(); ++g)
      if (group_names[g] == name) {
        if (g >= size_t(kMaxLightGroups)) {
          *error = "light group '" + name + "' is beyond the " + std::to_string(kMaxLightGroups) +
                   " groups an effect can read";
          return false;
        }
        *out = Component{Kind::group, int(g)};
        return true;
      }
    std::string valid;
    for (const std::string& g : group_names) valid += (valid.empty() ? "" : ", ") + g;
    *error = "unknown light group '" + name + "' (the scene's light groups: " + (valid.empty() ? "none" : valid) + ")";
    return false;
  }
  *error = "unknown component '" + text + "'; valid: " + component_names();
  return false;
}

Color Component::select(const Color& input, const LightBreakdown& b) const {
  switch (kind) {
    case Kind::total:
      return input;
    case Kind::direct:
      return b.direct();
    case Kind::indirect:
      return b.indirect();
    case Kind::diffuse:
      return b.diffuse();
    case Kind::specular:
      return b.specular();
    case Kind::direct_diffuse:
      return b.direct_diffuse;
    case Kind::direct_specular:
      return b.direct_specular;
    case Kind::indirect_diffuse:
      return b.indirect_diffuse;
    case Kind::indirect_specular:
      return b.indirect_specular;
    case Kind::emission:
      return b.emission;
    default:
      return group >= 0 && group < b.group_count ? b.group[size_t(group)] : Color(0.f);
  }
}

}  // namespace nytr::effector

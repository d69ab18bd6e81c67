// effector/effect_compiler.h — compiling a graph's effector part into an EffectProgram: what the
// effect nodes' compile steps (effector/nodes/*.cpp) use to read their parameters. Internal to the
// effector module; compile_effects() (effects.h) is the interface.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "effector/effects.h"
#include "pbs/graph.h"

namespace nytr::effector {

class EffectCompiler {
 public:
  EffectCompiler(const pbs::Graph& g, const std::vector<std::string>& groups, pbs::TextureFiles& files,
                 EffectProgram& p)
      : g_(g), groups_(groups), files_(files), p_(p), textures_(g, files, p.textures) {}

  InputError fail(const std::string& node, const std::string& param, const std::string& msg) const {
    return InputError(g_.file, g_.json_path + "/nodes/" + node + (param.empty() ? "" : "/" + param), msg);
  }

  float scalar(const pbs::Node& n, const std::string& param, float lo, float hi, bool lo_open = false) const {
    const pbs::Input& in = n.inputs.at(param);
    if (in.connected)
      throw fail(n.name, param,
                 "effect parameter '" + param + "' of '" + n.name + "' must be a constant number, not a texture");
    float v = in.value.get<float>();
    if (!(v >= lo && v <= hi) || (lo_open && v == lo))
      throw fail(n.name, param,
                 "value " + std::to_string(v) + " outside " + (lo_open ? "(" : "[") + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
    return v;
  }

  int integer(const pbs::Node& n, const std::string& param, int lo, int hi) const {
    float v = scalar(n, param, float(lo), float(hi));
    if (v != std::floor(v)) throw fail(n.name, param, "expected an integer, got " + std::to_string(v));
    return int(v);
  }

  Color constant_color(const pbs::Node& n, const std::string& param) const {
    const pbs::Input& in = n.inputs.at(param);
    if (in.connected)
      throw fail(n.name, param,
                 "effect parameter '" + param + "' of '" + n.name + "' must be a constant colour, not a texture");
    return in.value.is_number() ? Color(in.value.get<float>())
                                : Color(in.value[0].get<float>(), in.value[1].get<float>(), in.value[2].get<float>());
  }

  // A colour that may be a texture: compiled into the program's texture registers.
  pbs::TexSlot color(const pbs::Node& n, const std::string& param) { return textures_.slot(n, param); }

  Component component(const pbs::Node& n) const {
    Component c;
    std::string error;
    if (!Component::parse(n.inputs.at("component").value.get<std::string>(), groups_, &c, &error))
      throw fail(n.name, "component", error);
    return c;
  }

  // Refuses effect results inside the light-integration subtree of `root`.
  void check_physical(const std::string& root) const {
    std::set<std::string> seen;
    std::function<void(const std::string&)> walk = [&](const std::string& name) {
      if (!seen.insert(name).second) return;
      const pbs::Node& n = g_.nodes.at(name);
      for (const auto& [param, in] : n.inputs) {
        if (!in.connected) continue;
        if (g_.nodes.at(in.node).spec->kind == pbs::NodeKind::effector)
          throw fail(name, param,
                     "light-integration node '" + name + "' takes the effector result of '" + in.node +
                         "'; effect results may feed only effector nodes (path " + in.node + " -> " + name + ")");
        walk(in.node);
      }
    };
    walk(root);
  }

  // Compiles the node `name` (and its inputs first); returns {is_root, index}. The node's own
  // parameters are read by the compile step of its type (effector/nodes/nodes.h).
  std::pair<bool, int> visit(const std::string& name);
  // The whole effector part, from the graph's output (an outline there is kept aside).
  void run();

 private:
  const pbs::Graph& g_;
  const std::vector<std::string>& groups_;
  pbs::TextureFiles& files_;
  EffectProgram& p_;
  pbs::TextureCompiler textures_;
  std::map<std::string, std::pair<bool, int>> done_;
};

}  // namespace nytr::effector

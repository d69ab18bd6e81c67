#include "pbs/graph.h"

#include <algorithm>
#include <functional>
#include <set>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"

namespace nytr::pbs {
namespace {

using json = nlohmann::json;

std::string join_path(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : " -> ") + n;
  return s;
}

bool is_color_value(const json& v) {
  if (v.is_number()) return true;
  if (!v.is_array() || v.size() != 3) return false;
  for (const json& c : v)
    if (!c.is_number()) return false;
  return true;
}

}  // namespace

Graph Graph::parse(const json& tree, const std::string& material_name, const std::string& file,
                   const std::string& json_path, const std::string& base_dir) {
  Graph g;
  g.material_name = material_name;
  g.file = file;
  g.json_path = json_path;
  auto fail = [&](const std::string& where, const std::string& msg) -> InputError {
    return InputError(file, json_path + where, msg);
  };
  if (!tree.is_object()) throw fail("", "a material must be an object with \"nodes\" and \"output\"");
  for (auto it = tree.begin(); it != tree.end(); ++it)
    if (it.key() != "nodes" && it.key() != "output")
      log::warn(format_location(file, json_path + "/" + it.key(), "unknown key '" + it.key() + "' ignored"));
  if (!tree.contains("nodes") || !tree["nodes"].is_object() || tree["nodes"].empty())
    throw fail("/nodes", "expected an object of named nodes");
  if (!tree.contains("output") || !tree["output"].is_string()) throw fail("/output", "expected the name of the output node");
  g.output = tree["output"].get<std::string>();

  const json& nodes = tree["nodes"];
  for (auto it = nodes.begin(); it != nodes.end(); ++it) {
    const std::string where = "/nodes/" + it.key();
    const json& nj = it.value();
    if (!nj.is_object()) throw fail(where, "expected a node object with a \"type\"");
    if (!nj.contains("type") || !nj["type"].is_string()) throw fail(where + "/type", "expected a node type (string)");
    std::string type = nj["type"].get<std::string>();
    Node n;
    n.name = it.key();
    n.spec = find_node_spec(type);
    if (!n.spec) throw fail(where + "/type", "unknown node type '" + type + "'; valid types: " + node_type_list());
    for (auto p = nj.begin(); p != nj.end(); ++p) {
      if (p.key() == "type") continue;
      if (!n.spec->find_param(p.key()))
        log::warn(format_location(file, json_path + where + "/" + p.key(),
                                  "node type '" + type + "' has no parameter '" + p.key() + "'; ignored"));
    }
    for (const ParamSpec& ps : n.spec->params) {
      Input in;
      const std::string pwhere = where + "/" + ps.name;
      if (!nj.contains(ps.name)) {
        if (ps.default_json.empty()) throw fail(pwhere, "missing required parameter '" + ps.name + "'");
        in.value = json::parse(ps.default_json);
      } else {
        const json& v = nj[ps.name];
        switch (ps.type) {
          case SocketType::string:
            if (!v.is_string()) throw fail(pwhere, "expected a string");
            in.value = v;
            if (ps.name == "file") in.value = resolve_path(base_dir, v.get<std::string>());
            break;
          case SocketType::boolean:
            if (!v.is_boolean()) throw fail(pwhere, "expected true or false");
            in.value = v;
            break;
          case SocketType::lobes: {
            if (!v.is_array() || v.empty() || v.size() > 4)
              throw fail(pwhere, "expected 1 to 4 lobes, each [Cx, Cy, Cz, n] or [Cx, Cy, Cz, n, rho]");
            for (size_t i = 0; i < v.size(); ++i) {
              const json& l = v[i];
              bool good = l.is_array() && (l.size() == 4 || l.size() == 5);
              for (size_t j = 0; good && j < l.size(); ++j) good = l[j].is_number() && std::isfinite(l[j].get<double>());
              if (good) good = l[3].get<double>() >= 0.0 && l[3].get<double>() <= 1e4 && (l.size() == 4 || l[4].get<double>() >= 0.0);
              if (!good)
                throw fail(pwhere + "/" + std::to_string(i),
                           "expected [Cx, Cy, Cz, n] or [Cx, Cy, Cz, n, rho] with finite numbers, 0 <= n <= 1e4, rho >= 0");
            }
            in.value = v;
            break;
          }
          case SocketType::closure:
            if (!v.is_string())
              throw fail(pwhere, "expected the name of a light-integration node (a constant cannot be a light-integration result)");
            in.connected = true;
            in.node = v.get<std::string>();
            break;
          case SocketType::scalar:
          case SocketType::color:
            if (v.is_string()) {
              in.connected = true;
              in.node = v.get<std::string>();
            } else if (ps.type == SocketType::scalar ? v.is_number() : is_color_value(v)) {
              in.value = v;
            } else {
              throw fail(pwhere, ps.type == SocketType::scalar ? "expected a number or a texture node name"
                                                                : "expected a number, [r, g, b] or a texture node name");
            }
            if (!in.connected) {
              bool finite = true;
              if (v.is_number()) finite = std::isfinite(v.get<double>());
              else
                for (const json& c : v) finite = finite && std::isfinite(c.get<double>());
              if (!finite) throw fail(pwhere, "value is not finite");
            }
            break;
        }
      }
      n.inputs[ps.name] = std::move(in);
    }
    g.nodes[n.name] = std::move(n);
  }

  // Connections: target exists and has the right kind.
  for (auto& [name, n] : g.nodes) {
    for (const ParamSpec& ps : n.spec->params) {
      const Input& in = n.inputs[ps.name];
      if (!in.connected) continue;
      const std::string pwhere = "/nodes/" + name + "/" + ps.name;
      auto t = g.nodes.find(in.node);
      if (t == g.nodes.end()) throw fail(pwhere, "connects to unknown node '" + in.node + "'");
      NodeKind k = t->second.spec->kind;
      if (ps.type == SocketType::closure && k == NodeKind::texture)
        throw fail(pwhere, "parameter '" + name + "." + ps.name + "' needs a light-integration result, but '" + in.node +
                               "' is a texture node");
      if (ps.type != SocketType::closure && k != NodeKind::texture)
        throw fail(pwhere, "illumination fed back into reflectance: the " + std::string(to_string(k)) + " result of '" +
                               in.node + "' is wired into the " + to_string(ps.type) + " parameter '" + name + "." +
                               ps.name + "' (path " + in.node + " -> " + name + ")");
    }
  }

  // Cycles: depth-first search over every node, reporting the nodes on the cycle.
  std::map<std::string, int> state;  // 0 new, 1 on stack, 2 done
  std::vector<std::string> stack;
  std::function<void(const std::string&)> visit = [&](const std::string& name) {
    state[name] = 1;
    stack.push_back(name);
    const Node& n = g.nodes.at(name);
    for (const ParamSpec& ps : n.spec->params) {
      const Input& in = n.inputs.at(ps.name);
      if (!in.connected) continue;
      if (state[in.node] == 1) {
        auto from = std::find(stack.begin(), stack.end(), in.node);
        std::vector<std::string> cycle(from, stack.end());
        cycle.push_back(in.node);
        throw fail("/nodes/" + name + "/" + ps.name, "cycle in the shade tree: " + join_path(cycle));
      }
      if (state[in.node] == 0) visit(in.node);
    }
    stack.pop_back();
    state[name] = 2;
  };
  for (const auto& [name, n] : g.nodes)
    if (state[name] == 0) visit(name);

  auto out = g.nodes.find(g.output);
  if (out == g.nodes.end()) throw fail("/output", "output node '" + g.output + "' does not exist");
  if (out->second.spec->kind == NodeKind::texture)
    throw fail("/output", "the output '" + g.output + "' is a texture node; it must be a light-integration or effector node");
  std::set<std::string> used;
  std::function<void(const std::string&)> mark = [&](const std::string& name) {
    if (!used.insert(name).second) return;
    for (const auto& [p, in] : g.nodes.at(name).inputs)
      if (in.connected) mark(in.node);
  };
  mark(g.output);
  for (const auto& [name, n] : g.nodes)
    if (!used.count(name))
      log::warn(format_location(file, json_path + "/nodes/" + name, "node '" + name + "' is not connected to the output"));
  return g;
}

std::vector<std::string> Graph::reachable(NodeKind kind) const {
  std::vector<std::string> out;
  std::set<std::string> seen;
  std::function<void(const std::string&)> walk = [&](const std::string& name) {
    if (!seen.insert(name).second) return;
    const Node& n = nodes.at(name);
    if (n.spec->kind == kind) out.push_back(name);
    for (const auto& [p, in] : n.inputs)
      if (in.connected) walk(in.node);
  };
  walk(output);
  return out;
}

namespace {

class Compiler {
 public:
  Compiler(const Graph& g, ImageCache& images, CompiledMaterial& m) : g_(g), images_(images), m_(m) {}

  TexSlot slot(const Node& n, const std::string& param) {
    const Input& in = n.inputs.at(param);
    TexSlot s;
    if (!in.connected) {
      if (in.value.is_number()) s.value = Color(in.value.get<float>());
      else s.value = Color(in.value[0].get<float>(), in.value[1].get<float>(), in.value[2].get<float>());
      return s;
    }
    auto cached = tex_index_.find(in.node);
    if (cached != tex_index_.end()) return cached->second;
    const Node& t = g_.nodes.at(in.node);
    const std::string where = g_.json_path + "/nodes/" + t.name;
    if (t.spec->type == "constant") {
      s = slot(t, "value");
    } else if (t.spec->type == "image_texture") {
      Texture tex;
      tex.kind = Texture::Kind::image;
      tex.image = images_.load(t.inputs.at("file").value.get<std::string>(),
                               t.inputs.at("colorspace").value.get<std::string>(), g_.file, where + "/file");
      TexSlot sc = slot(t, "scale");
      if (!sc.is_constant())
        throw InputError(g_.file, where + "/scale", "a texture-valued scale is not supported by image_texture yet");
      tex.scale = sc.value;
      s.texture = int32_t(m_.textures.size());
      m_.textures.push_back(std::move(tex));
    } else {
      throw InputError(g_.file, where, "node type '" + t.spec->type + "' cannot be evaluated as a texture");
    }
    tex_index_[in.node] = s;
    return s;
  }

  float scalar(const Node& n, const std::string& param, float lo, float hi) {
    TexSlot s = slot(n, param);
    const std::string where = g_.json_path + "/nodes/" + n.name + "/" + param;
    if (!s.is_constant()) throw InputError(g_.file, where, "this parameter must be a constant number");
    float v = s.value.r;
    if (!(v >= lo && v <= hi))
      throw InputError(g_.file, where, "value " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " +
                                           std::to_string(hi) + "]");
    return v;
  }

  // GGX width: `alpha` when >= 0, else roughness² (lobes/microfacet.h).
  void alpha(const Node& n, ClosureTerm& t) {
    float a = scalar(n, "alpha", -1.f, 1.f);
    float a_eff = a >= 0.f ? a : roughness_to_alpha(scalar(n, "roughness", 0.f, 1.f));
    t.alpha = std::max(a_eff, 1e-3f);
  }

  // Flattens the closure rooted at `name` into weighted terms.
  void closure(const std::string& name, Color weight, std::vector<WeightFactor> factors) {
    const Node& n = g_.nodes.at(name);
    const std::string& type = n.spec->type;
    const std::string where = g_.json_path + "/nodes/" + name;
    ClosureTerm t;
    t.weight = weight;
    t.factors = factors;
    if (type == "add") {
      closure(n.inputs.at("a").node, weight, factors);
      closure(n.inputs.at("b").node, weight, factors);
      return;
    }
    if (type == "mix") {
      TexSlot f = slot(n, "factor");
      if (f.is_constant()) {
        float k = f.value.r;
        if (!(k >= 0.f && k <= 1.f)) throw InputError(g_.file, where + "/factor", "mix factor must be in [0, 1]");
        closure(n.inputs.at("a").node, weight * (1.f - k), factors);
        closure(n.inputs.at("b").node, weight * k, factors);
      } else {
        auto fa = factors, fb = factors;
        fa.push_back({f, true});
        fb.push_back({f, false});
        closure(n.inputs.at("a").node, weight, fa);
        closure(n.inputs.at("b").node, weight, fb);
      }
      return;
    }
    if (type == "lambert") {
      t.kind = ClosureTerm::Kind::lambert;
      t.color = slot(n, "color");
    } else if (type == "phong") {
      t.kind = ClosureTerm::Kind::phong;
      t.color = slot(n, "diffuse");
      t.specular = slot(n, "specular");
      t.exponent = scalar(n, "exponent", 0.f, 1e6f);
    } else if (type == "mirror") {
      t.kind = ClosureTerm::Kind::mirror;
      t.color = slot(n, "color");
    } else if (type == "dielectric") {
      t.kind = ClosureTerm::Kind::dielectric;
      t.color = slot(n, "color");
      t.ior = scalar(n, "ior", 1e-3f, 100.f);
    } else if (type == "conductor" || type == "rough_conductor") {
      t.kind = type == "conductor" ? ClosureTerm::Kind::conductor : ClosureTerm::Kind::rough_conductor;
      std::string preset = n.inputs.at("preset").value.get<std::string>();
      if (preset == "custom") {
        t.eta = slot(n, "eta");
        t.k = slot(n, "k");
      } else {
        Color eta, k;
        if (!conductor_preset(preset, &eta, &k))
          throw InputError(g_.file, where + "/preset", "unknown conductor preset '" + preset + "'; valid: " +
                                                           conductor_preset_names() + ", custom");
        t.eta.value = eta;
        t.k.value = k;
      }
      t.specular = slot(n, "color");
      if (type == "rough_conductor") alpha(n, t);
    } else if (type == "rough_dielectric") {
      t.kind = ClosureTerm::Kind::rough_dielectric;
      t.color = slot(n, "color");
      t.ior = scalar(n, "ior", 1e-3f, 100.f);
      alpha(n, t);
    } else if (type == "lafortune") {
      t.kind = ClosureTerm::Kind::lafortune;
      t.color = slot(n, "diffuse");
      t.specular = slot(n, "specular");
      LafortuneTerms terms;
      for (const json& l : n.inputs.at("lobes").value) {
        float nn = l[3].get<float>();
        float rho = l.size() == 5 ? l[4].get<float>() : 1.f;
        terms.t[terms.count++] = {l[0].get<float>(), l[1].get<float>(), l[2].get<float>(), nn, rho * (nn + 2.f) * kInv2Pi};
      }
      t.lafortune = uint32_t(m_.lafortune_terms.size());
      m_.lafortune_terms.push_back(terms);
    } else if (type == "emission") {
      t.kind = ClosureTerm::Kind::emission;
      t.color = slot(n, "color");
      t.strength = scalar(n, "strength", 0.f, 1e30f);
      t.two_sided = n.inputs.at("two_sided").value.get<bool>();
    } else {
      throw InputError(g_.file, where, "node type '" + type + "' is not evaluated by the physical renderer");
    }
    if (m_.terms.size() >= size_t(BSDF::kMaxLobes) * 2)
      throw InputError(g_.file, where, "too many terms in one material (at most " + std::to_string(BSDF::kMaxLobes) + " lobes)");
    m_.terms.push_back(std::move(t));
  }

 private:
  const Graph& g_;
  ImageCache& images_;
  CompiledMaterial& m_;
  std::map<std::string, TexSlot> tex_index_;
};

}  // namespace

CompiledMaterial compile(const Graph& graph, ImageCache& images) {
  CompiledMaterial m;
  m.name = graph.material_name;
  Compiler c(graph, images, m);
  const Node& out = graph.nodes.at(graph.output);
  if (out.spec->kind != NodeKind::light_integration)
    throw InputError(graph.file, graph.json_path + "/output",
                     "effector nodes are evaluated by nytr-effect; the physical renderer needs a light-integration output");
  c.closure(graph.output, Color(1.f), {});
  int lobes = 0;
  for (const ClosureTerm& t : m.terms) lobes += t.kind != ClosureTerm::Kind::emission;
  if (lobes > BSDF::kMaxLobes)
    throw InputError(graph.file, graph.json_path, "too many lobes in one material (at most " +
                                                      std::to_string(BSDF::kMaxLobes) + ")");
  return m;
}

CompiledMaterial compile_material(const nlohmann::json& tree, const std::string& material_name, const std::string& file,
                                  const std::string& json_path, const std::string& base_dir, ImageCache& images) {
  return compile(Graph::parse(tree, material_name, file, json_path, base_dir), images);
}

}  // namespace nytr::pbs

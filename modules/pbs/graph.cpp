#include "pbs/graph.h"

#include <algorithm>
#include <functional>
#include <limits>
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
  if (!tree.contains("output") || !tree["output"].is_string())
    throw fail("/output", "expected the name of the output node");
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
              for (size_t j = 0; good && j < l.size(); ++j)
                good = l[j].is_number() && std::isfinite(l[j].get<double>());
              if (good)
                good = l[3].get<double>() >= 0.0 && l[3].get<double>() <= 1e4 &&
                       (l.size() == 4 || l[4].get<double>() >= 0.0);
              if (!good)
                throw fail(
                    pwhere + "/" + std::to_string(i),
                    "expected [Cx, Cy, Cz, n] or [Cx, Cy, Cz, n, rho] with finite numbers, 0 <= n <= 1e4, rho >= 0");
            }
            in.value = v;
            break;
          }
          case SocketType::stops: {
            bool good = v.is_array() && !v.empty() && v.size() <= 64;
            double last = -std::numeric_limits<double>::infinity();
            for (size_t i = 0; good && i < v.size(); ++i) {
              const json& st = v[i];
              good = st.is_array() && st.size() == 2 && st[0].is_number() && std::isfinite(st[0].get<double>()) &&
                     is_color_value(st[1]) && st[0].get<double>() >= last;
              if (good) last = st[0].get<double>();
            }
            if (!good)
              throw fail(pwhere,
                         "expected 1 to 64 stops [position, colour] with finite, ascending positions "
                         "(colour: a number or [r, g, b])");
            in.value = v;
            break;
          }
          case SocketType::closure:
            if (!v.is_string())
              throw fail(
                  pwhere,
                  "expected the name of a light-integration node (a constant cannot be a light-integration result)");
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
              if (v.is_number())
                finite = std::isfinite(v.get<double>());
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
        throw fail(pwhere, "parameter '" + name + "." + ps.name + "' needs a light-integration result, but '" +
                               in.node + "' is a texture node");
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
    throw fail("/output",
               "the output '" + g.output + "' is a texture node; it must be a light-integration or effector node");
  std::set<std::string> used;
  std::function<void(const std::string&)> mark = [&](const std::string& name) {
    if (!used.insert(name).second) return;
    for (const auto& [p, in] : g.nodes.at(name).inputs)
      if (in.connected) mark(in.node);
  };
  mark(g.output);
  for (const auto& [name, n] : g.nodes)
    if (!used.count(name))
      log::warn(
          format_location(file, json_path + "/nodes/" + name, "node '" + name + "' is not connected to the output"));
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

int choice(const Graph& g, const Node& n, const std::string& param, const std::vector<std::string>& valid) {
  const std::string v = n.inputs.at(param).value.get<std::string>();
  for (size_t i = 0; i < valid.size(); ++i)
    if (valid[i] == v) return int(i);
  std::string list;
  for (const std::string& s : valid) list += (list.empty() ? "" : ", ") + s;
  throw InputError(g.file, g.json_path + "/nodes/" + n.name + "/" + param,
                   "'" + v + "' is not a valid " + param + "; valid: " + list);
}

// Hypsometric tints (a conventional lowland-green to snow-white progression over [0, 1]).
const std::vector<std::pair<float, Color>>& hypsometric_ramp() {
  static const std::vector<std::pair<float, Color>> r = {
      {0.00f, Color(0.005f, 0.100f, 0.030f)}, {0.15f, Color(0.050f, 0.250f, 0.050f)},
      {0.35f, Color(0.450f, 0.500f, 0.150f)}, {0.55f, Color(0.500f, 0.300f, 0.100f)},
      {0.75f, Color(0.300f, 0.180f, 0.100f)}, {0.90f, Color(0.600f, 0.600f, 0.600f)},
      {1.00f, Color(0.950f, 0.950f, 0.950f)}};
  return r;
}

}  // namespace

TextureCompiler::TextureCompiler(const Graph& g, TextureFiles& files, TextureProgram& program)
    : g_(g), files_(files), program_(program) {
  program_.files = &files_;
}

TexSlot TextureCompiler::slot(const Node& n, const std::string& param) {
  const Input& in = n.inputs.at(param);
  TexSlot s;
  if (!in.connected) {
    if (in.value.is_number())
      s.value = Color(in.value.get<float>());
    else
      s.value = Color(in.value[0].get<float>(), in.value[1].get<float>(), in.value[2].get<float>());
    return s;
  }
  return texture(in.node);
}

float TextureCompiler::constant(const Node& n, const std::string& param, float lo, float hi) {
  TexSlot s = slot(n, param);
  if (!s.is_constant())
    throw InputError(g_.file, g_.json_path + "/nodes/" + n.name + "/" + param,
                     "this parameter must be a constant number");
  check_range(n, param, s, lo, hi);
  return s.value.r;
}

TexSlot TextureCompiler::ranged(const Node& n, const std::string& param, float lo, float hi) {
  TexSlot s = slot(n, param);
  check_range(n, param, s, lo, hi);
  return s;
}

void TextureCompiler::check_range(const Node& n, const std::string& param, const TexSlot& s, float lo, float hi) const {
  if (!s.is_constant()) return;  // texture values are clamped where they are used
  for (int c = 0; c < 3; ++c) {
    float v = s.value[c];
    if (!(v >= lo && v <= hi))
      throw InputError(
          g_.file, g_.json_path + "/nodes/" + n.name + "/" + param,
          "value " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

TexSlot TextureCompiler::texture(const std::string& name) {
  if (auto cached = regs_.find(name); cached != regs_.end()) return cached->second;
  const Node& t = g_.nodes.at(name);
  const std::string where = g_.json_path + "/nodes/" + t.name;
  const std::string& type = t.spec->type;
  if (type == "constant") return regs_[name] = slot(t, "value");
  if (t.spec->kind != NodeKind::texture)
    throw InputError(g_.file, where, "node type '" + type + "' cannot be evaluated as a texture");
  static const std::vector<std::string> kCoords = {"uv", "world", "object"};
  TexOp op;
  auto emit_input = [&](TexOpKind kind) {
    TexOp u;
    u.kind = kind;
    return push(u, where);
  };
  if (type == "image_texture") {
    op.kind = TexOpKind::image;
    op.data = files_.open(t.inputs.at("file").value.get<std::string>(),
                          t.inputs.at("colorspace").value.get<std::string>(), g_.file, where + "/file");
    op.mode = uint8_t(choice(g_, t, "wrap", {"periodic", "clamp", "black", "mirror"}));
    op.mode2 = uint8_t(choice(g_, t, "interpolation", {"smartcubic", "cubic", "linear", "closest"}));
    op.in[0] = slot(t, "scale");
    const Input& uv = t.inputs.at("uv");
    op.in[1] = uv.connected || !uv.value.is_null() ? slot(t, "uv") : emit_input(TexOpKind::uv);
  } else if (type == "checker" || type == "grid") {
    op.kind = type == "checker" ? TexOpKind::checker : TexOpKind::grid;
    op.mode = uint8_t(choice(g_, t, "coordinates", kCoords));
    op.in[0] = slot(t, type == "checker" ? "color1" : "line_color");
    op.in[1] = slot(t, type == "checker" ? "color2" : "fill_color");
    op.in[2] = slot(t, "scale");
    if (type == "grid") op.in[3] = ranged(t, "line_width", 0.f, 1.f);
  } else if (type == "value_noise" || type == "fractal_noise") {
    op.kind = type == "value_noise" ? TexOpKind::value_noise : TexOpKind::fractal_noise;
    op.mode = uint8_t(choice(g_, t, "coordinates", kCoords));
    op.in[0] = slot(t, "scale");
    op.in[4] = ranged(t, "seed", 0.f, 65535.f);
    if (op.kind == TexOpKind::fractal_noise) {
      op.in[1] = ranged(t, "octaves", 1.f, 16.f);
      op.in[2] = ranged(t, "lacunarity", 1.f, 8.f);
      op.in[3] = ranged(t, "gain", 0.f, 1.f);
    }
  } else if (type == "blend") {
    op.kind = TexOpKind::blend;
    op.in[0] = slot(t, "a");
    op.in[1] = slot(t, "b");
    op.in[2] = ranged(t, "factor", 0.f, 1.f);
  } else if (type == "math") {
    op.kind = TexOpKind::math;
    op.mode = uint8_t(choice(g_, t, "operation",
                             {"add", "subtract", "multiply", "divide", "power", "minimum", "maximum", "clamp", "remap",
                              "abs", "one_minus"}));
    const char* names[] = {"a", "b", "min", "max", "to_min", "to_max"};
    for (int i = 0; i < 6; ++i) op.in[size_t(i)] = slot(t, names[i]);
  } else if (type == "ramp") {
    op.kind = TexOpKind::ramp;
    op.in[0] = slot(t, "input");
    op.in[1] = slot(t, "min");
    op.in[2] = slot(t, "max");
    ColorRamp ramp;
    ramp.interpolation = Interpolation(choice(g_, t, "interpolation", {"linear", "constant", "smooth"}));
    int preset = choice(g_, t, "preset", {"custom", "hypsometric", "grey"});
    if (preset == 1) {
      for (const auto& [pos, c] : hypsometric_ramp()) {
        ramp.positions.push_back(pos);
        ramp.colors.push_back(c);
      }
    } else if (preset == 2) {
      ramp.positions = {0.f, 1.f};
      ramp.colors = {Color(0.f), Color(1.f)};
    } else {
      for (const nlohmann::json& stop : t.inputs.at("stops").value) {
        ramp.positions.push_back(stop[0].get<float>());
        const nlohmann::json& c = stop[1];
        ramp.colors.push_back(c.is_number() ? Color(c.get<float>())
                                            : Color(c[0].get<float>(), c[1].get<float>(), c[2].get<float>()));
      }
    }
    op.data = uint32_t(program_.ramps.size());
    program_.ramps.push_back(std::move(ramp));
  } else if (type == "separate") {
    op.kind = TexOpKind::separate;
    op.mode = uint8_t(choice(g_, t, "channel", {"r", "g", "b", "luminance", "average"}));
    op.in[0] = slot(t, "input");
  } else if (type == "uv") {
    op.kind = TexOpKind::uv;
  } else if (type == "position" || type == "normal") {
    op.kind = type == "position" ? TexOpKind::position : TexOpKind::normal;
    op.mode = uint8_t(choice(g_, t, "space", {"object", "world"}));
  } else if (type == "object_id") {
    op.kind = TexOpKind::object_id;
    op.mode = uint8_t(choice(g_, t, "output", {"id", "random"}));
    op.in[0] = ranged(t, "seed", 0.f, 65535.f);
  } else if (type == "elevation" || type == "slope" || type == "aspect") {
    op.kind = type == "elevation" ? TexOpKind::elevation : type == "slope" ? TexOpKind::slope : TexOpKind::aspect;
    int axis = choice(g_, t, "up", {"x", "y", "z"});
    if (type == "aspect" && axis == 0)
      throw InputError(g_.file, where + "/up", "aspect needs up = z (north +y) or up = y (north -z)");
    op.mode = uint8_t(axis | (choice(g_, t, "space", {"object", "world"}) ? 4 : 0));
  } else if (type == "facing_ratio") {
    op.kind = TexOpKind::facing_ratio;
  } else {
    throw InputError(g_.file, where, "node type '" + type + "' cannot be evaluated as a texture");
  }
  return regs_[name] = push(op, where);
}

TexSlot TextureCompiler::push(const TexOp& op, const std::string& where) {
  if (program_.ops.size() >= size_t(TextureProgram::kMaxOps))
    throw InputError(g_.file, where,
                     "too many texture nodes in one tree (at most " + std::to_string(TextureProgram::kMaxOps) + ")");
  TexSlot s;
  s.reg = int32_t(program_.ops.size());
  program_.ops.push_back(op);
  return s;
}

namespace {

class Compiler {
 public:
  Compiler(const Graph& g, TextureFiles& files, CompiledMaterial& m) : g_(g), m_(m), tex_(g, files, m.program) {}

  TexSlot slot(const Node& n, const std::string& param) { return tex_.slot(n, param); }
  TexSlot ranged(const Node& n, const std::string& param, float lo, float hi) { return tex_.ranged(n, param, lo, hi); }

  // GGX width: `alpha` when >= 0, else roughness² (lobes/microfacet.h).
  void alpha(const Node& n, ClosureTerm& t) {
    TexSlot a = ranged(n, "alpha", -1.f, 1.f);
    if (!a.is_constant() || a.value.r >= 0.f) {
      t.scalar = a;
    } else {
      t.scalar = ranged(n, "roughness", 0.f, 1.f);
      t.alpha_from_roughness = true;
    }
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
    if (type == "normal_map" || type == "bump") {
      const NormalPerturbation::Kind kind =
          type == "bump" ? NormalPerturbation::Kind::bump : NormalPerturbation::Kind::normal_map;
      if (m_.normal.kind != NormalPerturbation::Kind::none && m_.normal.node != name)
        throw InputError(
            g_.file, where,
            "a material has one shading normal, but both '" + m_.normal.node + "' and '" + name + "' perturb it");
      m_.normal.kind = kind;
      m_.normal.node = name;
      m_.normal.input = slot(n, type == "bump" ? "height" : "color");
      m_.normal.strength = ranged(n, "strength", type == "bump" ? -1e30f : 0.f, 1e30f);
      size_t before = m_.terms.size();
      closure(n.inputs.at("input").node, weight, factors);
      covered_ += m_.terms.size() - before;
      return;
    }
    if (type == "lambert") {
      t.kind = ClosureTerm::Kind::lambert;
      t.color = slot(n, "color");
    } else if (type == "phong") {
      t.kind = ClosureTerm::Kind::phong;
      t.color = slot(n, "diffuse");
      t.specular = slot(n, "specular");
      t.scalar = ranged(n, "exponent", 0.f, 1e6f);
    } else if (type == "mirror") {
      t.kind = ClosureTerm::Kind::mirror;
      t.color = slot(n, "color");
    } else if (type == "dielectric") {
      t.kind = ClosureTerm::Kind::dielectric;
      t.color = slot(n, "color");
      t.eta = ranged(n, "ior", 1e-3f, 100.f);
    } else if (type == "conductor" || type == "rough_conductor") {
      t.kind = type == "conductor" ? ClosureTerm::Kind::conductor : ClosureTerm::Kind::rough_conductor;
      std::string preset = n.inputs.at("preset").value.get<std::string>();
      if (preset == "custom") {
        t.eta = slot(n, "eta");
        t.k = slot(n, "k");
      } else {
        Color eta, k;
        if (!conductor_preset(preset, &eta, &k))
          throw InputError(
              g_.file, where + "/preset",
              "unknown conductor preset '" + preset + "'; valid: " + conductor_preset_names() + ", custom");
        t.eta.value = eta;
        t.k.value = k;
      }
      t.specular = slot(n, "color");
      if (type == "rough_conductor") alpha(n, t);
    } else if (type == "rough_dielectric") {
      t.kind = ClosureTerm::Kind::rough_dielectric;
      t.color = slot(n, "color");
      t.eta = ranged(n, "ior", 1e-3f, 100.f);
      alpha(n, t);
    } else if (type == "lafortune") {
      t.kind = ClosureTerm::Kind::lafortune;
      t.color = slot(n, "diffuse");
      t.specular = slot(n, "specular");
      LafortuneTerms terms;
      for (const json& l : n.inputs.at("lobes").value) {
        float nn = l[3].get<float>();
        float rho = l.size() == 5 ? l[4].get<float>() : 1.f;
        terms.t[terms.count++] = {l[0].get<float>(), l[1].get<float>(), l[2].get<float>(), nn,
                                  rho * (nn + 2.f) * kInv2Pi};
      }
      t.lafortune = uint32_t(m_.lafortune_terms.size());
      m_.lafortune_terms.push_back(terms);
    } else if (type == "emission") {
      t.kind = ClosureTerm::Kind::emission;
      t.color = slot(n, "color");
      t.scalar = ranged(n, "strength", 0.f, 1e30f);
      t.two_sided = n.inputs.at("two_sided").value.get<bool>();
    } else {
      throw InputError(g_.file, where, "node type '" + type + "' is not evaluated by the physical renderer");
    }
    if (m_.terms.size() >= size_t(BSDF::kMaxLobes) * 2)
      throw InputError(g_.file, where,
                       "too many terms in one material (at most " + std::to_string(BSDF::kMaxLobes) + " lobes)");
    m_.terms.push_back(std::move(t));
  }

  // Terms under the normal_map/bump node: all of them must be (one shading frame per BSDF).
  size_t covered_ = 0;

 private:
  const Graph& g_;
  CompiledMaterial& m_;
  TextureCompiler tex_;
};

}  // namespace

CompiledMaterial compile(const Graph& graph, TextureFiles& files) {
  CompiledMaterial m;
  m.name = graph.material_name;
  Compiler c(graph, files, m);
  const Node& out = graph.nodes.at(graph.output);
  if (out.spec->kind != NodeKind::light_integration)
    throw InputError(
        graph.file, graph.json_path + "/output",
        "effector nodes are evaluated by nytr-effect; the physical renderer needs a light-integration output");
  c.closure(graph.output, Color(1.f), {});
  if (m.normal.kind != NormalPerturbation::Kind::none && c.covered_ != m.terms.size())
    throw InputError(graph.file, graph.json_path + "/nodes/" + m.normal.node,
                     "'" + m.normal.node +
                         "' perturbs the shading normal of part of the material only; a BSDF has one "
                         "shading frame, so put it where it covers every light-integration node (e.g. at the output)");
  m.finalize();
  int lobes = 0;
  for (const ClosureTerm& t : m.terms) lobes += t.kind != ClosureTerm::Kind::emission;
  if (lobes > BSDF::kMaxLobes)
    throw InputError(graph.file, graph.json_path,
                     "too many lobes in one material (at most " + std::to_string(BSDF::kMaxLobes) + ")");
  return m;
}

CompiledMaterial compile_material(const nlohmann::json& tree, const std::string& material_name, const std::string& file,
                                  const std::string& json_path, const std::string& base_dir, TextureFiles& files) {
  return compile(Graph::parse(tree, material_name, file, json_path, base_dir), files);
}

}  // namespace nytr::pbs

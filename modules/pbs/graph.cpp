#include "pbs/graph.h"

#include <algorithm>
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

  // Cycles and depth: one depth-first search over every node, iterative (a tree's depth is the
  // user's), reporting the nodes on a cycle. A node's depth is the longest chain of connections
  // beneath it; past kMaxDepth the tree is refused, so that the compilers, which recurse over
  // connections, stay within bounded stack.
  std::map<std::string, int> state;  // 0 new, 1 on stack, 2 done
  std::map<std::string, int> depth;  // of done nodes: 1 + the deepest input
  struct Visit {
    const Node* node;
    size_t param = 0;  // next parameter to follow
    int deepest = 0;   // deepest input so far
  };
  std::vector<Visit> stack;
  for (const auto& [root, root_node] : g.nodes) {
    if (state[root] != 0) continue;
    state[root] = 1;
    stack.push_back({&root_node});
    while (!stack.empty()) {
      Visit& f = stack.back();
      const std::vector<ParamSpec>& params = f.node->spec->params;
      if (f.param == params.size()) {
        const std::string& name = f.node->name;
        int d = f.deepest + 1;
        if (d > kMaxDepth)
          throw fail("/nodes/" + name, "material '" + material_name + "': the shade tree is more than " +
                                           std::to_string(kMaxDepth) + " nodes deep at node '" + name +
                                           "' (a chain of connections at most " + std::to_string(kMaxDepth) +
                                           " nodes long)");
        depth[name] = d;
        state[name] = 2;
        stack.pop_back();
        if (!stack.empty()) stack.back().deepest = std::max(stack.back().deepest, d);
        continue;
      }
      const ParamSpec& ps = params[f.param++];
      const Input& in = f.node->inputs.at(ps.name);
      if (!in.connected) continue;
      int& st = state[in.node];
      if (st == 1) {
        std::vector<std::string> cycle;
        size_t from = 0;
        while (stack[from].node->name != in.node) ++from;
        for (size_t i = from; i < stack.size(); ++i) cycle.push_back(stack[i].node->name);
        cycle.push_back(in.node);
        throw fail("/nodes/" + f.node->name + "/" + ps.name, "cycle in the shade tree: " + join_path(cycle));
      }
      if (st == 2) {
        f.deepest = std::max(f.deepest, depth[in.node]);
        continue;
      }
      st = 1;
      stack.push_back({&g.nodes.at(in.node)});  // invalidates f
    }
  }

  auto out = g.nodes.find(g.output);
  if (out == g.nodes.end()) throw fail("/output", "output node '" + g.output + "' does not exist");
  if (out->second.spec->kind == NodeKind::texture)
    throw fail("/output",
               "the output '" + g.output + "' is a texture node; it must be a light-integration or effector node");
  std::set<std::string> used;
  std::vector<std::string> pending = {g.output};
  while (!pending.empty()) {
    std::string name = std::move(pending.back());
    pending.pop_back();
    if (!used.insert(name).second) continue;
    for (const auto& [p, in] : g.nodes.at(name).inputs)
      if (in.connected) pending.push_back(in.node);
  }
  for (const auto& [name, n] : g.nodes)
    if (!used.count(name))
      log::warn(
          format_location(file, json_path + "/nodes/" + name, "node '" + name + "' is not connected to the output"));
  return g;
}

std::vector<std::string> Graph::reachable(NodeKind kind) const {
  // Depth-first, inputs in parameter-name order (each node where it is first reached), iterative.
  std::vector<std::string> out;
  std::set<std::string> seen;
  std::vector<std::string> pending = {output};
  while (!pending.empty()) {
    std::string name = std::move(pending.back());
    pending.pop_back();
    if (!seen.insert(name).second) continue;
    const Node& n = nodes.at(name);
    if (n.spec->kind == kind) out.push_back(name);
    for (auto it = n.inputs.rbegin(); it != n.inputs.rend(); ++it)
      if (it->second.connected) pending.push_back(it->second.node);
  }
  return out;
}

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

int TextureCompiler::choice(const Node& n, const std::string& param, const std::vector<std::string>& valid) const {
  const std::string v = n.inputs.at(param).value.get<std::string>();
  for (size_t i = 0; i < valid.size(); ++i)
    if (valid[i] == v) return int(i);
  std::string list;
  for (const std::string& s : valid) list += (list.empty() ? "" : ", ") + s;
  throw InputError(g_.file, g_.json_path + "/nodes/" + n.name + "/" + param,
                   "'" + v + "' is not a valid " + param + "; valid: " + list);
}

std::string TextureCompiler::where(const Node& n) const { return g_.json_path + "/nodes/" + n.name; }

TexSlot TextureCompiler::texture(const std::string& name) {
  if (auto cached = regs_.find(name); cached != regs_.end()) return cached->second;
  const Node& t = g_.nodes.at(name);
  if (t.spec->kind != NodeKind::texture || !t.spec->texture)
    throw InputError(g_.file, where(t), "node type '" + t.spec->type + "' cannot be evaluated as a texture");
  TexSlot s = t.spec->texture(*this, t);
  return regs_[name] = s;
}

TexSlot TextureCompiler::implicit(TexOpKind kind, const Node& n) {
  TexOp op;
  op.kind = kind;
  return push(op, n);
}

TexSlot TextureCompiler::push(const TexOp& op, const Node& n) {
  if (program_.ops.size() >= size_t(TextureProgram::kMaxOps))
    throw InputError(g_.file, where(n),
                     "too many texture nodes in one tree (at most " + std::to_string(TextureProgram::kMaxOps) + ")");
  TexSlot s;
  s.reg = int32_t(program_.ops.size());
  program_.ops.push_back(op);
  return s;
}

ClosureCompiler::ClosureCompiler(const Graph& g, TextureFiles& files, CompiledMaterial& m)
    : g_(g), m_(m), tex_(g, files, m.program) {}

InputError ClosureCompiler::error(const Node& n, const std::string& param, const std::string& message) const {
  return InputError(g_.file, g_.json_path + "/nodes/" + n.name + (param.empty() ? "" : "/" + param), message);
}

void ClosureCompiler::closure(const std::string& name, const Color& weight, const std::vector<WeightFactor>& factors) {
  const Node& n = g_.nodes.at(name);
  if (n.spec->kind != NodeKind::light_integration || !n.spec->closure)
    throw error(n, "", "node type '" + n.spec->type + "' is not evaluated by the physical renderer");
  n.spec->closure(*this, n, weight, factors);
}

ClosureTerm ClosureCompiler::term(const Color& weight, const std::vector<WeightFactor>& factors) const {
  ClosureTerm t;
  t.weight = weight;
  t.factors = factors;
  return t;
}

void ClosureCompiler::emit(const Node& n, ClosureTerm t) {
  if (m_.terms.size() >= size_t(BSDF::kMaxLobes) * 2)
    throw error(n, "", "too many terms in one material (at most " + std::to_string(BSDF::kMaxLobes) + " lobes)");
  m_.terms.push_back(std::move(t));
}

void ClosureCompiler::perturb_normal(const Node& n, NormalPerturbation::Kind kind, const std::string& input,
                                     float strength_lo, const Color& weight, const std::vector<WeightFactor>& factors) {
  if (m_.normal.kind != NormalPerturbation::Kind::none && m_.normal.node != n.name)
    throw error(n, "",
                "a material has one shading normal, but both '" + m_.normal.node + "' and '" + n.name + "' perturb it");
  m_.normal.kind = kind;
  m_.normal.node = n.name;
  m_.normal.input = slot(n, input);
  m_.normal.strength = ranged(n, "strength", strength_lo, 1e30f);
  size_t before = m_.terms.size();
  closure(n.inputs.at("input").node, weight, factors);
  covered += m_.terms.size() - before;
}

CompiledMaterial compile(const Graph& graph, TextureFiles& files) {
  CompiledMaterial m;
  m.name = graph.material_name;
  ClosureCompiler c(graph, files, m);
  const Node& out = graph.nodes.at(graph.output);
  if (out.spec->kind != NodeKind::light_integration)
    throw InputError(
        graph.file, graph.json_path + "/output",
        "effector nodes are evaluated by nytr-effect; the physical renderer needs a light-integration output");
  c.closure(graph.output, Color(1.f), {});
  if (m.normal.kind != NormalPerturbation::Kind::none && c.covered != m.terms.size())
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

// pbs/graph.h — building, validating and compiling shade trees (DESIGN.md §2).
//
// A tree is JSON: {"nodes": {name: {"type": T, param: constant | "node name"}}, "output": name}.
// Validation checks every rule before anything is compiled: known node types (an unknown one lists
// the valid ones), known parameters (an unknown one is a warning), value types, connections of the
// right kind (a light-integration result wired into a texture or BSDF parameter is an error naming
// the path), no cycles (the error names the nodes on the cycle), and an output of light-integration
// or effector kind. Every message names the file and the JSON path.
#pragma once

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "pbs/material.h"
#include "pbs/node.h"

namespace nytr::pbs {

struct Input {
  bool connected = false;
  std::string node;      // when connected
  nlohmann::json value;  // when constant
};

struct Node {
  std::string name;
  const NodeSpec* spec = nullptr;
  std::map<std::string, Input> inputs;  // every parameter of the spec, defaults filled in
};

struct Graph {
  // The longest chain of connections a tree may have (a tree past it is refused at parse): the
  // compilers recurse over connections, and no useful tree comes near it (a program holds at most
  // 64 texture ops, a material 16 terms, an effect program 32 nodes).
  static constexpr int kMaxDepth = 256;

  std::string material_name;
  std::string file, json_path;  // where the tree came from, for messages
  std::map<std::string, Node> nodes;
  std::string output;

  // Parses and validates (throws InputError). `base_dir` resolves relative file parameters.
  static Graph parse(const nlohmann::json& tree, const std::string& material_name, const std::string& file,
                     const std::string& json_path, const std::string& base_dir);
  // The nodes of a given kind reachable from the output (the physical / effector split).
  std::vector<std::string> reachable(NodeKind kind) const;
};

// Compiles the texture inputs of a graph's nodes into one TextureProgram: the physical part's
// compiler uses it for light-integration parameters, the effector for effect-node parameters.
// Each texture node becomes one op, once, however many parameters read it: texture() calls the
// compile function of the node's registry entry (NodeSpec::texture) the first time.
class TextureCompiler {
 public:
  TextureCompiler(const Graph& g, TextureFiles& files, TextureProgram& program);
  // A scalar or colour parameter: its constant, or the register of the connected texture node.
  TexSlot slot(const Node& n, const std::string& param);
  // As slot(), but a constant must lie in [lo, hi] (texture values are clamped where used).
  TexSlot ranged(const Node& n, const std::string& param, float lo, float hi);
  // A parameter that must be a constant in [lo, hi] (an error names it otherwise).
  float constant(const Node& n, const std::string& param, float lo, float hi);

  // For the nodes' compile functions (nodes/*.cpp):
  // The index of a string parameter's value in `valid` (an error lists the valid values otherwise).
  int choice(const Node& n, const std::string& param, const std::vector<std::string>& valid) const;
  // Appends `op` for node `n`; returns the register it writes (an error past kMaxOps ops).
  TexSlot push(const TexOp& op, const Node& n);
  // An op of `kind` with no inputs, for an implicit input of node `n` (the image texture's uv).
  TexSlot implicit(TexOpKind kind, const Node& n);
  TextureFiles& files() { return files_; }
  TextureProgram& program() { return program_; }
  const Graph& graph() const { return g_; }
  // The JSON path of node `n` ("/materials/m/nodes/n"), for messages.
  std::string where(const Node& n) const;

 private:
  TexSlot texture(const std::string& name);
  void check_range(const Node& n, const std::string& param, const TexSlot& s, float lo, float hi) const;
  const Graph& g_;
  TextureFiles& files_;
  TextureProgram& program_;
  std::map<std::string, TexSlot> regs_;
};

// Compiles the light-integration part of a graph into a CompiledMaterial's terms: closure() calls
// the compile function of the node's registry entry (NodeSpec::closure), which emits terms or
// compiles its own closure inputs with the weight they get.
class ClosureCompiler {
 public:
  ClosureCompiler(const Graph& g, TextureFiles& files, CompiledMaterial& m);

  // Flattens the closure rooted at node `name` into weighted terms.
  void closure(const std::string& name, const Color& weight, const std::vector<WeightFactor>& factors);

  // For the nodes' compile functions (nodes/*.cpp):
  TexSlot slot(const Node& n, const std::string& param) { return tex_.slot(n, param); }
  TexSlot ranged(const Node& n, const std::string& param, float lo, float hi) { return tex_.ranged(n, param, lo, hi); }
  // A new term with the weight the nodes above give it.
  ClosureTerm term(const Color& weight, const std::vector<WeightFactor>& factors) const;
  // Appends a term of node `n` (an error past the material's lobe limit).
  void emit(const Node& n, ClosureTerm term);
  // normal_map and bump: makes node `n` the material's normal perturbation of `kind`, read from
  // parameter `input` and scaled by `strength` (a constant at least `strength_lo`), and compiles
  // its closure input beneath it. A material has one shading frame: a second perturbing node is
  // an error, and so is one that does not cover every term (checked by compile()).
  void perturb_normal(const Node& n, NormalPerturbation::Kind kind, const std::string& input, float strength_lo,
                      const Color& weight, const std::vector<WeightFactor>& factors);
  CompiledMaterial& material() { return m_; }
  const Graph& graph() const { return g_; }
  // An InputError at node `n`'s parameter `param` (the node itself when empty).
  InputError error(const Node& n, const std::string& param, const std::string& message) const;

  // Terms under the normal_map/bump node: all of them must be (one shading frame per BSDF).
  size_t covered = 0;

 private:
  const Graph& g_;
  CompiledMaterial& m_;
  TextureCompiler tex_;
};

// Compiles the physical (light-integration) part of a validated graph.
CompiledMaterial compile(const Graph& graph, TextureFiles& files);

// parse + compile in one step.
CompiledMaterial compile_material(const nlohmann::json& tree, const std::string& material_name, const std::string& file,
                                  const std::string& json_path, const std::string& base_dir,
                                  TextureFiles& files = TextureFiles::shared());

}  // namespace nytr::pbs

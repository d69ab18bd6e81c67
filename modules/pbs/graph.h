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

class ImageCache;

struct Graph {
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

// Shares decoded images (environment maps) between lights, by resolved path.
class ImageCache {
 public:
  std::shared_ptr<const Image> load(const std::string& path, const std::string& colorspace, const std::string& file,
                                    const std::string& where);

 private:
  std::map<std::string, std::shared_ptr<const Image>> images_;
};

// Compiles the texture inputs of a graph's nodes into one TextureProgram: the physical part's
// compiler uses it for light-integration parameters, the effector for effect-node parameters.
// Each texture node becomes one op, once, however many parameters read it.
class TextureCompiler {
 public:
  TextureCompiler(const Graph& g, TextureFiles& files, TextureProgram& program);
  // A scalar or colour parameter: its constant, or the register of the connected texture node.
  TexSlot slot(const Node& n, const std::string& param);
  // As slot(), but a constant must lie in [lo, hi] (texture values are clamped where used).
  TexSlot ranged(const Node& n, const std::string& param, float lo, float hi);
  // A parameter that must be a constant in [lo, hi] (an error names it otherwise).
  float constant(const Node& n, const std::string& param, float lo, float hi);

 private:
  TexSlot texture(const std::string& name);
  TexSlot push(const TexOp& op, const std::string& where);
  void check_range(const Node& n, const std::string& param, const TexSlot& s, float lo, float hi) const;
  const Graph& g_;
  TextureFiles& files_;
  TextureProgram& program_;
  std::map<std::string, TexSlot> regs_;
};

// Compiles the physical (light-integration) part of a validated graph.
CompiledMaterial compile(const Graph& graph, TextureFiles& files);

// parse + compile in one step.
CompiledMaterial compile_material(const nlohmann::json& tree, const std::string& material_name, const std::string& file,
                                  const std::string& json_path, const std::string& base_dir,
                                  TextureFiles& files = TextureFiles::shared());

}  // namespace nytr::pbs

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

// Shares decoded images between materials (by resolved path).
class ImageCache {
 public:
  std::shared_ptr<const Image> load(const std::string& path, const std::string& colorspace,
                                    const std::string& file, const std::string& where);

 private:
  std::map<std::string, std::shared_ptr<const Image>> images_;
};

// Compiles the physical (light-integration) part of a validated graph.
CompiledMaterial compile(const Graph& graph, ImageCache& images);

// parse + compile in one step.
CompiledMaterial compile_material(const nlohmann::json& tree, const std::string& material_name,
                                  const std::string& file, const std::string& json_path,
                                  const std::string& base_dir, ImageCache& images);

}  // namespace nytr::pbs

// pbs/node.h — the shade-tree node registry: every node type with its kind, sockets, manual and
// compile step.
//
// The registry is the single source of truth: the graph builder validates against it, the compilers
// call the compile function its entry carries, and `nytr-render --list nodes` / `--describe NODE`
// print it. A physical node is one file under nodes/ (its NodeSpec and compile step; a texture
// node's evaluation in the header beside it) and one line in nodes/nodes.h; README.md has the
// recipe for each kind. The effector's nodes are described in registry_effector.cpp and compiled
// by modules/effector/nodes/ (pbs validates graphs of both halves, the effector evaluates them).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::pbs {

struct Node;
struct TexSlot;
struct WeightFactor;
class TextureCompiler;
class ClosureCompiler;

// The compile step of a texture node: emits its op into the compiler's program and returns the
// slot that holds its value (TextureCompiler::push), or a constant.
using TextureCompileFn = TexSlot (*)(TextureCompiler& c, const Node& n);
// The compile step of a light-integration node: adds its terms (ClosureCompiler::emit) with the
// weight the nodes above give it, or compiles its closure inputs (ClosureCompiler::closure).
using ClosureCompileFn = void (*)(ClosureCompiler& c, const Node& n, const Color& weight,
                                  const std::vector<WeightFactor>& factors);

// DESIGN.md §2: the kind decides which half of the architecture evaluates a node.
enum class NodeKind { texture, light_integration, effector };
enum class SocketType { scalar, color, closure, string, boolean, lobes, stops };

const char* to_string(NodeKind kind);
const char* to_string(SocketType type);

struct ParamSpec {
  std::string name;
  SocketType type;
  std::string default_json;  // JSON text of the default; empty = required
  std::string doc;
  // scalar and colour parameters accept texture connections; closure parameters accept only
  // light-integration connections; string, boolean, lobe-list and ramp-stop parameters take
  // constants only. A default of "null" means "not given": the node uses an implicit input (the
  // image texture's uv is then the surface's).
};

struct NodeSpec {
  std::string type;
  NodeKind kind;
  SocketType output;
  std::string doc;
  std::vector<ParamSpec> params;
  // The compile step: `texture` for texture nodes, `closure` for light-integration nodes; effector
  // nodes have neither (modules/effector/nodes/ compiles them).
  TextureCompileFn texture = nullptr;
  ClosureCompileFn closure = nullptr;
  const ParamSpec* find_param(const std::string& name) const;
};

// Every node: the physical ones of nodes/nodes.h, then the effector's.
const std::vector<NodeSpec>& node_specs();
// The effector half's nodes (registry_effector.cpp), appended to node_specs().
std::vector<NodeSpec> effector_node_specs();
const NodeSpec* find_node_spec(const std::string& type);
// "lambert, phong, ..." for error messages.
std::string node_type_list();
// Text of `--list nodes` and `--describe NODE` (throws UsageError listing the valid names).
std::string list_nodes_text();
// The first sentence of a node's manual, as --list prints it: up to the first full stop that ends a
// sentence (followed by a space and a capital letter, or the end), not one of an abbreviation
// ("et al.", "e.g."), an operator written " . " or a stop inside brackets.
std::string first_sentence(const std::string& doc);
std::string describe_node_text(const std::string& type);

}  // namespace nytr::pbs

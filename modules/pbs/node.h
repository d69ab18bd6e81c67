// pbs/node.h — the shade-tree node registry: every node type with its kind, sockets and manual.
//
// The registry is the single source of truth: the graph builder validates against it, the compiler
// dispatches on it, and `nytr-render --list nodes` / `--describe NODE` print it. Adding a node is
// one entry in registry.cpp plus its lobe or texture code.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace nytr::pbs {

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
  const ParamSpec* find_param(const std::string& name) const;
};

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

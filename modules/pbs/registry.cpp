// The node registry: the physical nodes of nodes/nodes.h (each entry, in nodes/NAME.cpp, is the
// node's manual and compile step), then the effector's (registry_effector.cpp), and the text of
// `--list nodes` and `--describe NODE`.
#include <cctype>
#include <sstream>

#include "core/error.h"
#include "pbs/node.h"
#include "pbs/node_catalogue.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

const char* to_string(NodeKind kind) {
  switch (kind) {
    case NodeKind::texture:
      return "texture";
    case NodeKind::light_integration:
      return "light-integration";
    case NodeKind::effector:
      return "effector";
  }
  return "effector";  // not reached: the switch covers every NodeKind
}
const char* to_string(SocketType type) {
  switch (type) {
    case SocketType::scalar:
      return "scalar";
    case SocketType::color:
      return "color";
    case SocketType::closure:
      return "light-integration";
    case SocketType::string:
      return "string";
    case SocketType::lobes:
      return "lobe list";
    case SocketType::stops:
      return "ramp stops";
    case SocketType::boolean:
      return "boolean";
  }
  return "boolean";  // not reached: the switch covers every SocketType
}

const ParamSpec* NodeSpec::find_param(const std::string& name) const {
  for (const ParamSpec& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

namespace {

std::vector<NodeSpec> physical_node_specs() {
#define NYTR_NODE_ENTRY(name) name##_node(),
  return {NYTR_PHYSICAL_NODES(NYTR_NODE_ENTRY)};
#undef NYTR_NODE_ENTRY
}

}  // namespace

const std::vector<NodeSpec>& node_specs() {
  static const std::vector<NodeSpec> specs = [] {
    std::vector<NodeSpec> all = physical_node_specs();
    for (NodeSpec& s : effector_node_specs()) all.push_back(std::move(s));
    return all;
  }();
  return specs;
}

const NodeSpec* find_node_spec(const std::string& type) {
  for (const NodeSpec& s : node_specs())
    if (s.type == type) return &s;
  return nullptr;
}

std::string node_type_list() {
  std::string s;
  for (const NodeSpec& spec : node_specs()) s += (s.empty() ? "" : ", ") + spec.type;
  return s;
}

std::string first_sentence(const std::string& doc) {
  static const char* const abbreviations[] = {"al", "e.g", "i.e", "etc", "cf", "vs", "eq", "Eq", "Fig", "approx"};
  int depth = 0;
  for (size_t i = 0; i < doc.size(); ++i) {
    const char c = doc[i];
    if (c == '(' || c == '[' || c == '{') ++depth;
    if ((c == ')' || c == ']' || c == '}') && depth > 0) --depth;
    if (c != '.' || depth > 0 || i == 0 || doc[i - 1] == ' ') continue;
    if (i + 1 < doc.size()) {
      if (doc[i + 1] != ' ') continue;  // 0.5, e.g, file.png
      size_t j = i + 1;
      while (j < doc.size() && doc[j] == ' ') ++j;
      if (j < doc.size() && !(std::isupper(static_cast<unsigned char>(doc[j])) || doc[j] == '`')) continue;
    }
    size_t w = i;  // the word before the stop
    while (w > 0 && (std::isalpha(static_cast<unsigned char>(doc[w - 1])) || doc[w - 1] == '.')) --w;
    const std::string word = doc.substr(w, i - w);
    bool abbreviation = false;
    for (const char* a : abbreviations) abbreviation = abbreviation || word == a;
    if (!abbreviation) return doc.substr(0, i + 1);
  }
  return doc;
}

std::string list_nodes_text() {
  std::ostringstream out;
  for (const NodeSpec& s : node_specs()) {
    std::string first = first_sentence(s.doc);
    out << s.type << std::string(s.type.size() < 16 ? 16 - s.type.size() : 1, ' ') << "[" << to_string(s.kind) << "] "
        << first << "\n";
  }
  return out.str();
}

std::string describe_node_text(const std::string& type) {
  const NodeSpec* s = find_node_spec(type);
  if (!s) throw UsageError("unknown node type '" + type + "'; valid types: " + node_type_list());
  std::ostringstream out;
  out << s->type << " (" << to_string(s->kind) << " node, output: " << to_string(s->output) << ")\n  " << s->doc
      << "\nParameters:\n";
  for (const ParamSpec& p : s->params) {
    out << "  " << p.name << " (" << to_string(p.type) << ", "
        << (p.default_json.empty() ? std::string("required") : "default " + p.default_json) << "): " << p.doc << "\n";
  }
  return out.str();
}

Catalogue node_catalogue() {
  return {"nodes", "a shade-tree node", list_nodes_text,
          [](const std::string& name) { return find_node_spec(name) != nullptr; }, describe_node_text};
}

}  // namespace nytr::pbs

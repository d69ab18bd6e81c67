// core/catalogue.h — `--list KIND` and `--describe NAME`, written once for every tool that prints a
// registry (shade-tree nodes, integrators). Each registry offers its Catalogue (pbs/node.h,
// integrators/integrator.h); a tool adds the ones it knows and prints what was asked.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace nytr {

struct Catalogue {
  std::string kind;                             // the --list value: "nodes", "integrators"
  std::string noun;                             // one entry in --describe's help: "a shade-tree node", "an integrator"
  std::function<std::string()> list;            // `--list KIND`: one line per entry
  std::function<bool(const std::string&)> has;  // whether NAME is one of its entries
  std::function<std::string(const std::string&)> describe;  // an entry's manual (UsageError if unknown)
};

class CatalogueOptions {
 public:
  // Adds --list and --describe to `app` over `catalogues` (at least one).
  CatalogueOptions(CLI::App& app, std::vector<Catalogue> catalogues);
  // After parsing: writes what --list or --describe asked for to `out` and returns true (the tool
  // then exits 0); false when neither was given. --describe NAME prints the manual of the first
  // catalogue that has NAME; when none has it, the first catalogue's error (a UsageError listing its
  // names). An unknown --list kind is a UsageError naming the kinds.
  bool print(std::FILE* out = stdout) const;

 private:
  std::vector<Catalogue> catalogues_;
  std::string list_, describe_;
};

}  // namespace nytr

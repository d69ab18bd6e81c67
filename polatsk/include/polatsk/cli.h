// polatsk/cli.h — the cluster options every tool with parallel work shares (DESIGN.md §6, §7):
//   --cluster HOST:PORT    offload the tool's tasks to the polatsk cluster that node belongs to
//   --cluster-keys DIR     CURVE keys of that cluster (polatsk-node --make-keys); needed off loopback
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace polatsk {

// Adds both options; `cluster` receives HOST:PORT ("" = local), the keys go to set_cluster_keys().
void add_cluster_options(CLI::App& app, std::string& cluster);

}  // namespace polatsk

#include "polatsk/cli.h"

#include <CLI/CLI.hpp>

#include "polatsk/pool.h"

namespace polatsk {

void add_cluster_options(CLI::App& app, std::string& cluster) {
  app.add_option("--cluster", cluster,
                 "Offload the work to the polatsk cluster of the node at HOST:PORT; this process works too")
      ->type_name("HOST:PORT");
  app.add_option_function<std::string>(
         "--cluster-keys", [](const std::string& dir) { set_cluster_keys(dir); },
         "CURVE key directory of the cluster (polatsk-node --make-keys DIR)")
      ->type_name("DIR");
}

}  // namespace polatsk

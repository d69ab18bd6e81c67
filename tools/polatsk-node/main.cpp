// polatsk-node: one member of a polatsk cluster (polatsk/README.md). It links every task library of
// the toolkit, so any tool's --cluster can send it work.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "core/error.h"
#include "core/tool.h"
#include "effector/effect_render.h"
#include "effector/through_specular.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "integrators/photon/photon_map.h"
#include "polatsk/builtin.h"
#include "polatsk/node.h"
#include "render/render.h"

int main(int argc, char** argv) {
  CLI::App app{"polatsk-node: a node of a polatsk cluster; tools offload their tasks to it with --cluster HOST:PORT"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, false);
  polatsk::NodeOptions node;
  std::string status, make_keys;
  app.add_option("--listen", node.listen, "Address to listen on, HOST:PORT (other members reach the node there)");
  app.add_option("--join", node.join, "Any member of the cluster to join, HOST:PORT (omit to start a new cluster)");
  app.add_option("--keys", node.keys, "CURVE key directory (made by --make-keys); without it: loopback only")
      ->type_name("DIR");
  app.add_option("--speed", node.speed_fraction,
                 "Run every task at this fraction of full speed (emulates a slow PC for tests and benchmarks)")
      ->check(CLI::Range(0.01, 1.0));
  app.add_option("--blob-cache", node.blob_cache_mb,
                 "Bound on the node's blob cache, in MiB (a whole number >= 1): past it the least recently used "
                 "blobs no running task holds are dropped, and fetched again from the client when a task asks "
                 "again (default: a quarter of this machine's RAM, " +
                     std::to_string(polatsk::default_blob_cache_mb()) + " MiB here)")
      ->type_name("MB")
      ->check(CLI::Range(1ll, 1ll << 30));
  app.add_option("--status", status, "Print the member list as the node at HOST:PORT sees it, then exit");
  app.add_option("--make-keys", make_keys, "Write a new cluster key directory, then exit")->type_name("DIR");
  return nytr::run_tool("polatsk-node", app, argc, argv, common, [&]() -> int {
    nytr::render::register_render_tasks();
    nytr::effector::register_effect_tasks();
    nytr::effector::register_specular_tasks();
    nytr::integrators::photon::register_photon_tasks();
    nytr::integrators::irrcache::register_irrcache_tasks();
    polatsk::register_builtin_tasks();
    if (!make_keys.empty()) {
      polatsk::make_cluster_keys(make_keys);
      std::printf("cluster keys written to %s: copy the directory to every machine and pass --keys %s\n",
                  make_keys.c_str(), make_keys.c_str());
      return 0;
    }
    if (!status.empty()) {
      auto members = polatsk::cluster_status(status, node.keys);
      std::printf("%-28s %7s %9s %6s %10s %8s\n", "node", "threads", "speed", "load", "done", "heard");
      for (const auto& m : members)
        std::printf("%-28s %7u %9.1f %6u %10llu %7.1fs\n", m.address.c_str(), m.threads, m.speed, m.load, m.done,
                    m.age);
      return 0;
    }
    if (node.listen.empty()) throw nytr::UsageError("no --listen HOST:PORT given (or --status / --make-keys)");
    node.threads = common.threads;
    return polatsk::run_node(node);
  });
}

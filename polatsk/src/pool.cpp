#include "polatsk/pool.h"

#include "cluster_pool.h"
#include "local_pool.h"

namespace polatsk {

namespace {
std::string& keys_default() {
  static std::string dir;
  return dir;
}
}  // namespace

void set_cluster_keys(const std::string& dir) { keys_default() = dir; }
const std::string& cluster_keys() { return keys_default(); }

std::unique_ptr<Pool> make_pool(const PoolOptions& options) {
  if (options.threads < 0)
    throw nytr::UsageError("--threads must be 0 (all cores) or more, got " + std::to_string(options.threads));
  if (!options.cluster.empty()) {
    PoolOptions o = options;
    if (o.keys.empty()) o.keys = cluster_keys();
    return make_cluster_pool(o);
  }
  return std::make_unique<LocalPool>(options.threads, options.blobs);
}

}  // namespace polatsk

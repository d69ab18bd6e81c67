#include "polatsk/pool.h"

#include "local_pool.h"

namespace polatsk {

std::unique_ptr<Pool> make_pool(const PoolOptions& options) {
  if (options.threads < 0)
    throw nytr::UsageError("--threads must be 0 (all cores) or more, got " + std::to_string(options.threads));
  if (!options.cluster.empty())
    throw nytr::UsageError("--cluster " + options.cluster + ": cluster backend not built yet");
  return std::make_unique<LocalPool>(options.threads, options.blobs);
}

}  // namespace polatsk

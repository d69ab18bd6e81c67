// Cluster backend (private header): the calling process schedules its batch over the cluster's nodes
// and its own threads (polatsk/README.md).
#pragma once

#include <memory>
#include <string>

#include "polatsk/pool.h"

namespace polatsk {

struct ClusterCounters {
  uint64_t sent = 0, results = 0, duplicates = 0, late = 0, reissued = 0, speculative = 0;
  uint64_t dropped_nodes = 0, local_results = 0, bytes_out = 0, bytes_in = 0;
  uint64_t local_waited = 0;  // local copies still running when the batch was decided
  double local_wait = 0;      // seconds run() waited for them
};

std::unique_ptr<Pool> make_cluster_pool(const PoolOptions& options);

}  // namespace polatsk

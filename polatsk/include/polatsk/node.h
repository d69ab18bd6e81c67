// polatsk/node.h — a cluster node (what tools/polatsk-node runs) and the cluster's status.
//
// A node listens on one address, runs the tasks clients send it on its own threads and spreads the
// member list by gossip: started with `join`, it needs one other member's address and learns the
// rest. See polatsk/README.md for the protocol, placement, faults and security.
#pragma once

#include <string>
#include <vector>

namespace polatsk {

struct NodeOptions {
  std::string listen;  // "host:port" to bind; without keys only a loopback address is accepted
  std::string join;    // "host:port" of any member, or "" to start a new cluster
  int threads = 0;     // 0 = all cores
  std::string keys;    // CURVE key directory (make_cluster_keys), "" = none
  // Runs every task this much slower (1 = full speed, 0.25 = a quarter: each task is followed by a
  // pause of three times its run time). Emulates a slow PC in tests and benchmarks.
  double speed_fraction = 1.0;
  // Bound on the blob cache in MiB (--blob-cache MB): past it, the least recently used blobs no
  // running task holds are dropped, and fetched again from the client when asked again. 0 = the
  // default, default_blob_cache_mb().
  long long blob_cache_mb = 0;
};

// A quarter of this machine's physical memory, in MiB (at least 256).
long long default_blob_cache_mb();

// Runs the node until SIGINT/SIGTERM; returns the exit code. Throws nytr::UsageError for a bad
// address, a non-loopback one without keys, or a negative blob_cache_mb; nytr::InputError for
// unreadable keys.
int run_node(const NodeOptions& options);

struct NodeStatus {
  std::string address;
  unsigned threads = 0;
  double speed = 0;   // calibrated work units per second per thread
  unsigned load = 0;  // tasks queued or running
  unsigned long long done = 0;
  double age = 0;  // seconds since the asked node last heard this node's heartbeat grow
};
// The member list as one node (`address`, "host:port") sees it; the first entry is that node.
// Throws nytr::RuntimeError when it does not answer within `timeout_seconds`.
std::vector<NodeStatus> cluster_status(const std::string& address, const std::string& keys = {},
                                       double timeout_seconds = 3.0);

// Writes a new CURVE key directory (cluster key pair, member key pair, authorized_keys).
void make_cluster_keys(const std::string& dir);

}  // namespace polatsk

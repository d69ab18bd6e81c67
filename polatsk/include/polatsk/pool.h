// polatsk/pool.h — running batches of tasks (DESIGN.md §6). Tools include this header only.
//
//   auto pool = polatsk::make_pool({.threads = opts.threads, .cluster = opts.cluster});
//   BlobId scene = pool->blobs().put(scene_bytes);
//   pool->blobs().put_materialised(scene, scene_ptr);           // local mode: no rebuild
//   std::vector<polatsk::Task> tasks;
//   for (const Tile& t : tiles) tasks.push_back({"render.tile", polatsk::TaskArgs::of(TileArgs{scene, t})});
//   auto status = pool->run(std::move(tasks),
//       [&](polatsk::TaskId id, std::vector<uint8_t> r) { film.add(tiles[id], r); },  // serial
//       progress.fn());
//
// The tools never see which backend runs the tasks: the local one (a TBB work-stealing pool) or,
// with --cluster host:port, a cluster backend that re-issues lost tasks and drops duplicate results
// by task id. Because task functions are pure and sampling is deterministic, the results are the same.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/progress.h"
#include "polatsk/blob.h"
#include "polatsk/task.h"

namespace polatsk {

// The batch was stopped before every task finished (thrown by TaskContext::throw_if_cancelled, and
// the error a tool may throw when run() returns RunStatus::cancelled). Exit code 1.
class Cancelled : public nytr::RuntimeError {
 public:
  Cancelled() : nytr::RuntimeError("polatsk: cancelled") {}
};

enum class RunStatus {
  completed,  // every task ran and its result was delivered
  cancelled,  // stopped by progress returning false, SIGINT/SIGTERM or a task throwing Cancelled;
              // the results delivered so far are valid (write them to a partial file)
};

// Receives each finished task's result exactly once, never from two threads at a time (a mutex
// serialises the calls), in no particular order. An exception thrown here stops the batch like a
// task's would.
using ResultFn = std::function<void(TaskId id, std::vector<uint8_t> result)>;

struct PoolOptions {
  int threads = 0;           // local worker threads; 0 = all the cores this process may use
  std::string cluster = {};  // "" = run locally; "host:port" = any node of a cluster (polatsk-node)
  // Store shared by the tasks; null = the pool makes its own. Pass one to keep blobs and
  // materialised objects across pools.
  std::shared_ptr<BlobStore> blobs = {};
  // (Fields below come after the three above, which callers may give by position.)
  std::string keys = {};  // CURVE key directory for the cluster; "" = the one set_cluster_keys gave
  // Cluster only: false = this process schedules but runs no task itself (benchmarks of remote calls).
  bool local_work = true;
};

class Pool {
 public:
  virtual ~Pool() = default;

  // Runs one batch; task i gets TaskId i. Every task name is resolved before anything runs (an
  // unknown name throws, listing the registered ones). `progress` is called serially with the
  // fraction of tasks done and the label "tasks"; returning false cancels. Cancellation stops
  // scheduling; tasks already running in this process finish (their results are delivered) or
  // throw Cancelled (dropped); on the cluster backend, tasks running on other nodes are cancelled
  // and a result they send afterwards is dropped. When a task or on_result throws, the batch stops
  // the same way and, once no task is running, the first exception is rethrown (a nytr::Error keeps
  // its type and exit code). A batch is over when run() returns, whatever its status: no task of
  // it (nor a speculative copy of one, on the cluster backend) still runs in this process, so the
  // caller may change what the tasks read.
  [[nodiscard]] virtual RunStatus run(std::vector<Task> tasks, ResultFn on_result, nytr::ProgressFn progress = {}) = 0;

  // Threads that run tasks at once (local), or the sum over the cluster's nodes.
  virtual int worker_count() const = 0;
  virtual BlobStore& blobs() = 0;
  // One line for logs: "local, 8 threads".
  virtual std::string describe() const = 0;
};

// Empty `cluster`: the local backend. Otherwise the cluster backend, whose calling process is a node
// too (its `threads` run tasks beside the cluster's). Throws nytr::UsageError for threads < 0 or a
// malformed address, nytr::RuntimeError when the cluster does not answer.
std::unique_ptr<Pool> make_pool(const PoolOptions& options = {});

// The process-wide default of PoolOptions::keys (a tool's --cluster-keys DIR).
void set_cluster_keys(const std::string& dir);
const std::string& cluster_keys();

}  // namespace polatsk

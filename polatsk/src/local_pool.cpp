#include "local_pool.h"

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <atomic>
#include <exception>
#include <mutex>

#include "polatsk/interrupt.h"

namespace polatsk {

namespace {

// Resolves every name up front, so a typo fails the batch before any work is done. Batches are
// usually one name repeated: remember the last one.
std::vector<const TaskFn*> resolve(const std::vector<Task>& tasks) {
  std::vector<const TaskFn*> fns(tasks.size());
  const std::string* last_name = nullptr;
  const TaskFn* last_fn = nullptr;
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (!last_name || tasks[i].name != *last_name) {
      last_fn = &find_task(tasks[i].name);
      last_name = &tasks[i].name;
    }
    fns[i] = last_fn;
  }
  return fns;
}

}  // namespace

LocalPool::LocalPool(int threads, std::shared_ptr<BlobStore> blobs)
    : oversubscribe_(
          threads > tbb::info::default_concurrency()
              ? std::make_optional<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads)
              : std::nullopt),
      arena_(threads > 0 ? threads : tbb::task_arena::automatic),
      workers_(0),
      blobs_(blobs ? std::move(blobs) : std::make_shared<BlobStore>()) {
  arena_.initialize();
  workers_ = arena_.max_concurrency();
}

std::string LocalPool::describe() const {
  return "local, " + std::to_string(workers_) + (workers_ == 1 ? " thread" : " threads");
}

RunStatus LocalPool::run(std::vector<Task> tasks, ResultFn on_result, nytr::ProgressFn progress) {
  const std::vector<const TaskFn*> fns = resolve(tasks);
  const size_t n = tasks.size();
  const std::string label = "tasks";

  if (progress && !progress(0.0, label) && n > 0) return RunStatus::cancelled;
  if (n == 0) return RunStatus::completed;
  if (interrupt_requested()) return RunStatus::cancelled;

  std::atomic<bool> stop{false};  // what TaskContext::cancelled() reads
  tbb::task_group_context group;  // cancelling it stops TBB from starting the rest of the range
  std::mutex mutex;               // serialises on_result and progress; guards the fields below
  size_t done = 0;
  long last_permille = 0;
  std::exception_ptr error;

  auto halt = [&] {
    stop.store(true, std::memory_order_relaxed);
    group.cancel_group_execution();
  };
  auto fail_locked = [&](std::exception_ptr e) {
    if (!error) error = std::move(e);
    halt();
  };

  auto run_one = [&](size_t i) {
    if (stop.load(std::memory_order_relaxed)) return;
    if (interrupt_requested()) return halt();
    TaskContext ctx(i, tbb::this_task_arena::current_thread_index(), workers_, *blobs_, stop);
    std::vector<uint8_t> result;
    try {
      result = (*fns[i])(ctx, tasks[i].args);
    } catch (const Cancelled&) {
      return halt();  // abandoned: its result is not delivered
    } catch (...) {
      std::lock_guard lock(mutex);
      return fail_locked(std::current_exception());
    }

    std::lock_guard lock(mutex);
    if (error) return;  // the batch failed: deliver nothing more
    // Isolated: should on_result or progress run parallel loops of their own, this thread must not
    // pick up another task of this batch while it holds the mutex (that task would wait on it).
    tbb::this_task_arena::isolate([&] {
      try {
        if (on_result) on_result(i, std::move(result));
        ++done;
        long permille = static_cast<long>(done * 1000 / n);
        if (progress && (permille != last_permille || done == n)) {
          last_permille = permille;
          if (!progress(static_cast<double>(done) / static_cast<double>(n), label)) halt();
        }
      } catch (...) {
        fail_locked(std::current_exception());
      }
    });
  };

  arena_.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 1),
        [&](const tbb::blocked_range<size_t>& r) {
          for (size_t i = r.begin(); i != r.end(); ++i) run_one(i);
        },
        tbb::simple_partitioner(), group);
  });

  // parallel_for has returned: no task of this batch is running any more.
  if (error) std::rethrow_exception(error);
  return done == n ? RunStatus::completed : RunStatus::cancelled;
}

}  // namespace polatsk

// polatsk/task.h — what a task is: a registered function name, an argument record of at most 512
// bytes, and a small result (DESIGN.md §6).
//
// Tasks carry no pointers: everything a task needs is either in its argument record (plain bytes,
// so the same record can cross the network to a cluster node) or in a shared blob named by content
// hash (polatsk/blob.h) that the task looks up through its TaskContext.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace polatsk {

class BlobStore;

// Position of the task in the batch handed to Pool::run (0, 1, 2, ...). Deterministic, so a cluster
// backend that re-issues a task can drop the duplicate result by id, and a tool can use it as an
// index into its own per-task data.
using TaskId = uint64_t;

inline constexpr size_t kMaxArgBytes = 512;

// A type that may be an argument record: plain bytes, small enough.
template <class T>
concept ArgRecord = std::is_trivially_copyable_v<T> && sizeof(T) <= kMaxArgBytes;

// Fixed-capacity byte buffer holding one task's arguments (no heap allocation).
class TaskArgs {
 public:
  TaskArgs() = default;
  // Copies move only the bytes in use: batches of thousands of tasks are copied cheaply.
  TaskArgs(const TaskArgs& o) : size_(o.size_) { std::memcpy(data_.data(), o.data_.data(), o.size_); }
  TaskArgs& operator=(const TaskArgs& o) {
    size_ = o.size_;
    std::memmove(data_.data(), o.data_.data(), o.size_);
    return *this;
  }

  template <class T>
  static TaskArgs of(const T& record) {
    static_assert(std::is_trivially_copyable_v<T>, "polatsk: a task argument record must be trivially copyable");
    static_assert(sizeof(T) <= kMaxArgBytes,
                  "polatsk: a task argument record is at most 512 bytes; put bulky data in a blob");
    TaskArgs a;
    std::memcpy(a.data_.data(), &record, sizeof(T));
    a.size_ = sizeof(T);
    return a;
  }
  // Runtime form (e.g. a record received from the network); throws nytr::RuntimeError above 512 bytes.
  static TaskArgs from_bytes(const void* data, size_t size);
  static TaskArgs from_bytes(std::span<const uint8_t> bytes) { return from_bytes(bytes.data(), bytes.size()); }

  // The record as T; throws nytr::RuntimeError when the stored size is not sizeof(T).
  template <class T>
  T as() const {
    static_assert(std::is_trivially_copyable_v<T>, "polatsk: a task argument record must be trivially copyable");
    if (size_ != sizeof(T)) throw_size_mismatch(size_, sizeof(T));
    T record;
    std::memcpy(&record, data_.data(), sizeof(T));
    return record;
  }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const uint8_t* data() const { return data_.data(); }
  std::span<const uint8_t> bytes() const { return {data_.data(), size_}; }

 private:
  [[noreturn]] static void throw_size_mismatch(size_t have, size_t want);

  uint32_t size_ = 0;
  std::array<uint8_t, kMaxArgBytes> data_;  // bytes past size_ are unspecified
};

// One unit of work. `cost` is an optional estimate of the run time in arbitrary units (0 = unknown,
// a fine-grained task); the local backend ignores it, a cluster backend uses it for placement
// (DESIGN.md §6: coarse tasks go where their predicted run time is lowest).
struct Task {
  std::string name;
  TaskArgs args;
  float cost = 0.0f;
};

// What a running task may see of the pool. Built by the backend, one per task execution.
class TaskContext {
 public:
  TaskContext(TaskId id, int worker_index, int worker_count, BlobStore& blobs, const std::atomic<bool>& cancel)
      : id_(id), worker_index_(worker_index), worker_count_(worker_count), blobs_(&blobs), cancel_(&cancel) {}

  TaskId task_id() const { return id_; }
  // Index of the executing thread in [0, worker_count()); no two tasks running at the same time share
  // one (locally it is the thread's TBB arena slot), so it picks per-thread scratch memory. On a
  // cluster node it indexes that node's threads.
  int worker_index() const { return worker_index_; }
  int worker_count() const { return worker_count_; }
  BlobStore& blobs() const { return *blobs_; }

  // True once the batch is stopping (progress returned false, SIGINT/SIGTERM, another task failed).
  // A long task should poll it and call throw_if_cancelled(): its unfinished result is then dropped
  // rather than delivered.
  bool cancelled() const { return cancel_->load(std::memory_order_relaxed); }
  void throw_if_cancelled() const;  // throws polatsk::Cancelled

 private:
  TaskId id_;
  int worker_index_, worker_count_;
  BlobStore* blobs_;
  const std::atomic<bool>* cancel_;
};

// Time a task spends setting up what later tasks on the same process reuse (fetching a blob,
// building an object from one with BlobStore::materialise, restoring a cached state) is set apart
// from its run time: a cluster learns each node's speed from run times alone, so the node's first
// task of a scene, which builds it, does not make that node look slow for the rest of the render.
// BlobStore counts its fetches and builds itself; a task marks other such work with a SetupScope.
// Scopes nest: only the outermost counts.
class SetupScope {
 public:
  SetupScope();
  ~SetupScope();
  SetupScope(const SetupScope&) = delete;
  SetupScope& operator=(const SetupScope&) = delete;

  // Seconds of setup the calling thread counted since its last call (a backend reads it after a
  // task and subtracts it from the task's measured run time).
  static double take_thread_seconds();

 private:
  int64_t start_ns_ = -1;  // -1: an inner scope
};

// A task function. It may throw any nytr::Error (the batch stops and run() rethrows it) or
// polatsk::Cancelled. It must be a pure function of its arguments and blobs: a cluster may run a
// task twice and keep either result.
using TaskFn = std::function<std::vector<uint8_t>(TaskContext&, const TaskArgs&)>;

// How big one task of a name is, declared at registration; it picks the cluster's placement policy
// (polatsk/README.md, "Placement"). The local backend ignores it.
enum class Grain : uint8_t {
  fine,    // microseconds to a few milliseconds: sent to a node drawn at random, weighted by speed
  coarse,  // tens of milliseconds or more (a tile): sent where its predicted completion is earliest
};

// Process-wide registry of task functions. Registering a name twice is a programming error
// (NYTR_CHECK). Returns true so that it can initialise a static (see POLATSK_TASK).
bool register_task(const std::string& name, TaskFn fn, Grain grain = Grain::fine);
// The function registered under `name`; throws nytr::RuntimeError listing the registered names.
const TaskFn& find_task(const std::string& name);
bool has_task(const std::string& name);
Grain task_grain(const std::string& name);  // throws like find_task
std::vector<std::string> task_names();      // sorted

namespace detail {
[[noreturn]] void throw_result_size_mismatch(size_t have, size_t want, bool array);
}

// Small helpers to turn plain values into result bytes and back.
template <class T>
std::vector<uint8_t> result_of(const T& value) {
  static_assert(std::is_trivially_copyable_v<T>, "polatsk: a result record must be trivially copyable");
  std::vector<uint8_t> r(sizeof(T));
  std::memcpy(r.data(), &value, sizeof(T));
  return r;
}
template <class T>
std::vector<uint8_t> result_of_span(std::span<const T> values) {
  static_assert(std::is_trivially_copyable_v<T>, "polatsk: a result record must be trivially copyable");
  std::vector<uint8_t> r(values.size_bytes());
  if (!values.empty()) std::memcpy(r.data(), values.data(), values.size_bytes());
  return r;
}
// Throw nytr::RuntimeError when the byte count does not fit T.
template <class T>
T result_as(std::span<const uint8_t> bytes) {
  static_assert(std::is_trivially_copyable_v<T>, "polatsk: a result record must be trivially copyable");
  if (bytes.size() != sizeof(T)) detail::throw_result_size_mismatch(bytes.size(), sizeof(T), false);
  T value;
  std::memcpy(&value, bytes.data(), sizeof(T));
  return value;
}
template <class T>
std::vector<T> result_as_vector(std::span<const uint8_t> bytes) {
  static_assert(std::is_trivially_copyable_v<T>, "polatsk: a result record must be trivially copyable");
  if (bytes.size() % sizeof(T) != 0) detail::throw_result_size_mismatch(bytes.size(), sizeof(T), true);
  std::vector<T> values(bytes.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

}  // namespace polatsk

#define POLATSK_CONCAT_INNER_(a, b) a##b
#define POLATSK_CONCAT_(a, b) POLATSK_CONCAT_INNER_(a, b)
// Registers `fn` under `name` during static initialisation:
//   POLATSK_TASK("render.tile", render_tile);
// A static library's object that nothing else references is dropped by the linker, and its tasks with
// it: link such libraries whole ($<LINK_LIBRARY:WHOLE_ARCHIVE,...>) or register from a function the
// tool calls (see polatsk/README.md).
#define POLATSK_TASK(name, fn)                                                                \
  [[maybe_unused]] static const bool POLATSK_CONCAT_(polatsk_task_registered_, __COUNTER__) = \
      ::polatsk::register_task(name, fn)

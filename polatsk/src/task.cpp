#include "polatsk/task.h"

#include <chrono>
#include <map>
#include <shared_mutex>

#include "core/check.h"
#include "core/error.h"
#include "polatsk/pool.h"

namespace polatsk {

TaskArgs TaskArgs::from_bytes(const void* data, size_t size) {
  if (size > kMaxArgBytes)
    throw nytr::RuntimeError("polatsk: a task argument record is at most " + std::to_string(kMaxArgBytes) +
                             " bytes, got " + std::to_string(size) + "; put bulky data in a blob");
  TaskArgs a;
  if (size > 0) std::memcpy(a.data_.data(), data, size);
  a.size_ = static_cast<uint32_t>(size);
  return a;
}

void TaskArgs::throw_size_mismatch(size_t have, size_t want) {
  throw nytr::RuntimeError("polatsk: task argument record holds " + std::to_string(have) +
                           " bytes, but the task reads a " + std::to_string(want) + "-byte record");
}

namespace detail {
void throw_result_size_mismatch(size_t have, size_t want, bool array) {
  throw nytr::RuntimeError("polatsk: task result holds " + std::to_string(have) + " bytes, expected " +
                           (array ? "a multiple of " : "") + std::to_string(want));
}
}  // namespace detail

void TaskContext::throw_if_cancelled() const {
  if (cancelled()) throw Cancelled();
}

namespace {
struct SetupClock {
  int depth = 0;
  int64_t ns = 0;
};
thread_local SetupClock tl_setup;
int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

SetupScope::SetupScope() {
  if (tl_setup.depth++ == 0) start_ns_ = now_ns();
}

SetupScope::~SetupScope() {
  --tl_setup.depth;
  if (start_ns_ >= 0) tl_setup.ns += now_ns() - start_ns_;
}

double SetupScope::take_thread_seconds() {
  double s = double(tl_setup.ns) * 1e-9;
  tl_setup.ns = 0;
  return s;
}

namespace {

struct Registry {
  std::shared_mutex mutex;
  std::map<std::string, TaskFn> tasks;  // node-based: references stay valid as tasks are added
  std::map<std::string, Grain> grains;
};

Registry& registry() {
  static Registry r;  // function-local: safe to use from other translation units' static initialisers
  return r;
}

}  // namespace

bool register_task(const std::string& name, TaskFn fn, Grain grain) {
  NYTR_CHECK_MSG(!name.empty() && fn, "polatsk: a task needs a name and a function");
  Registry& r = registry();
  std::unique_lock lock(r.mutex);
  bool inserted = r.tasks.emplace(name, std::move(fn)).second;
  r.grains[name] = grain;
  NYTR_CHECK_MSG(inserted, ("polatsk: task '" + name + "' registered twice").c_str());
  return true;
}

const TaskFn& find_task(const std::string& name) {
  Registry& r = registry();
  std::shared_lock lock(r.mutex);
  auto it = r.tasks.find(name);
  if (it != r.tasks.end()) return it->second;
  std::string known;
  for (const auto& [n, fn] : r.tasks) known += (known.empty() ? "" : ", ") + n;
  throw nytr::RuntimeError("polatsk: unknown task '" + name +
                           "'; registered tasks: " + (known.empty() ? "(none)" : known));
}

Grain task_grain(const std::string& name) {
  find_task(name);  // the same error for an unknown name
  Registry& r = registry();
  std::shared_lock lock(r.mutex);
  return r.grains.at(name);
}

bool has_task(const std::string& name) {
  Registry& r = registry();
  std::shared_lock lock(r.mutex);
  return r.tasks.count(name) != 0;
}

std::vector<std::string> task_names() {
  Registry& r = registry();
  std::shared_lock lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, fn] : r.tasks) names.push_back(n);
  return names;
}

}  // namespace polatsk

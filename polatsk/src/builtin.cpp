#include "polatsk/builtin.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>

#include "core/error.h"
#include "core/file.h"
#include "polatsk/task.h"

namespace polatsk {
namespace {

double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::vector<uint8_t> sin_task(TaskContext&, const TaskArgs& args) {
  SinArgs a = args.as<SinArgs>();
  double x = a.x;
  for (uint32_t i = 0; i < a.rounds; ++i) x = std::sin(x) + 0.5;
  return result_of(x);
}

std::vector<uint8_t> spin_task(TaskContext& ctx, const TaskArgs& args) {
  SpinArgs a = args.as<SpinArgs>();
  if (a.bytes < 8 || a.bytes > 65536) throw nytr::RuntimeError("polatsk.spin: result size must be 8..65536 bytes");
  // Busy on this thread's CPU clock, so a node slowed by sharing its cores takes longer, as a real
  // task would.
  double until = thread_seconds() + a.micros * 1e-6;
  volatile double sink = 1;
  while (thread_seconds() < until) {
    for (int i = 0; i < 1000; ++i) sink = std::sin(sink);
    if (ctx.cancelled()) ctx.throw_if_cancelled();
  }
  return spin_result(a);
}

std::vector<uint8_t> blob_task(TaskContext& ctx, const TaskArgs& args) {
  BlobArgs a = args.as<BlobArgs>();
  BlobStore::BytesPtr bytes = ctx.blobs().get(a.blob);  // held until the task ends
  auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(a.millis);
  while (std::chrono::steady_clock::now() < until) {
    ctx.throw_if_cancelled();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return result_of(nytr::hash_bytes(bytes->data(), bytes->size(), a.seed));
}

}  // namespace

std::vector<uint8_t> spin_result(const SpinArgs& a) {
  std::vector<uint8_t> out(a.bytes);
  uint64_t z = a.seed ^ (uint64_t(a.bytes) << 32);
  for (size_t i = 0; i < out.size(); ++i) {
    // splitmix64
    z += 0x9e3779b97f4a7c15ull;
    uint64_t v = z;
    v = (v ^ (v >> 30)) * 0xbf58476d1ce4e5b9ull;
    v = (v ^ (v >> 27)) * 0x94d049bb133111ebull;
    out[i] = uint8_t(v ^ (v >> 31));
  }
  return out;
}

void register_builtin_tasks() {
  static const bool once = [] {
    register_task("polatsk.sin", sin_task, Grain::fine);
    register_task("polatsk.spin", spin_task, Grain::coarse);
    register_task("polatsk.blob", blob_task, Grain::coarse);
    return true;
  }();
  (void)once;
}

}  // namespace polatsk

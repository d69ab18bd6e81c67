// Per-task overhead of the local pool: empty tasks per second, against plain tbb::parallel_for over
// the same number of items in the same process (one item per TBB task, and TBB's default chunking).
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>

#include "polatsk/pool.h"

namespace {

std::atomic<uint64_t> g_sink{0};

std::vector<uint8_t> empty_task(polatsk::TaskContext&, const polatsk::TaskArgs&) { return {}; }
POLATSK_TASK("bench.empty", empty_task);

void BM_polatsk_empty(benchmark::State& state) {
  auto pool = polatsk::make_pool({});
  const size_t n = static_cast<size_t>(state.range(0));
  std::vector<polatsk::Task> tasks(n, polatsk::Task{"bench.empty", polatsk::TaskArgs::of(uint64_t{1})});
  for (auto _ : state) {
    state.PauseTiming();  // run() consumes its batch; the copy is the tool's cost, not the pool's
    std::vector<polatsk::Task> batch = tasks;
    state.ResumeTiming();
    uint64_t count = 0;
    auto status = pool->run(std::move(batch), [&](polatsk::TaskId, std::vector<uint8_t>) { ++count; });
    benchmark::DoNotOptimize(status);
    g_sink += count;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["workers"] = pool->worker_count();
}

void BM_tbb_parallel_for_grain1(benchmark::State& state) {
  tbb::task_arena arena;
  const size_t n = static_cast<size_t>(state.range(0));
  for (auto _ : state) {
    std::atomic<uint64_t> count{0};
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<size_t>(0, n, 1),
          [&](const tbb::blocked_range<size_t>& r) { count.fetch_add(r.size(), std::memory_order_relaxed); },
          tbb::simple_partitioner());
    });
    g_sink += count.load();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
}

void BM_tbb_parallel_for_auto(benchmark::State& state) {
  tbb::task_arena arena;
  const size_t n = static_cast<size_t>(state.range(0));
  for (auto _ : state) {
    std::atomic<uint64_t> count{0};
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
        count.fetch_add(r.size(), std::memory_order_relaxed);
      });
    });
    g_sink += count.load();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
}

}  // namespace

BENCHMARK(BM_polatsk_empty)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_tbb_parallel_for_grain1)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_tbb_parallel_for_auto)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();

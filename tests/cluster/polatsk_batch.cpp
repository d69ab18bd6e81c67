// polatsk-batch: runs batches of polatsk's built-in tasks through a pool (local, or --cluster) and
// prints a digest of every result in task order, so a test can compare a cluster run with a local
// one bit for bit, and a benchmark can time calls (tests/cluster, benchmarks/polatsk_bench.sh).
//
//   polatsk-batch --kind spin --tasks 64 --micros 20000 [--cluster 127.0.0.1:7000] [-v]
//   polatsk-batch --kind sin --tasks 200000 --batches 3          # pipelined throughput
//   polatsk-batch --kind sin --tasks 1 --batches 2000            # single-call latency
//   polatsk-batch --kind blob --tasks 12 --blobs 3 --blob-kb 600  # task i reads blob i % 3
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "core/file.h"
#include "core/tool.h"
#include "polatsk/builtin.h"
#include "polatsk/cli.h"
#include "polatsk/pool.h"

int main(int argc, char** argv) {
  CLI::App app{"polatsk-batch: batches of polatsk's built-in tasks, digest of the results"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, false);
  std::string cluster, kind = "spin";
  int tasks = 16, batches = 1, micros = 1000, bytes = 8, rounds = 1;
  bool no_local = false;
  polatsk::add_cluster_options(app, cluster);
  app.add_flag("--no-local", no_local, "With --cluster: this process runs no task itself (remote calls only)");
  int blobs = 1, blob_kb = 64;
  app.add_option("--kind", kind, "sin (fine), spin (coarse) or blob (coarse, reads a blob)")
      ->check(CLI::IsMember({"sin", "spin", "blob"}));
  app.add_option("--blobs", blobs, "blob: distinct blobs, task i reads blob i % N (holding it --micros / 1000 ms)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--blob-kb", blob_kb, "blob: KiB per blob")->check(CLI::Range(1, 1 << 20));
  app.add_option("--tasks", tasks, "Tasks per batch")->check(CLI::Range(1, 10000000));
  app.add_option("--batches", batches, "Batches run one after the other")->check(CLI::Range(1, 1000000));
  app.add_option("--micros", micros, "spin: CPU microseconds per task")->check(CLI::Range(0, 100000000));
  app.add_option("--bytes", bytes, "spin: result bytes per task")->check(CLI::Range(8, 65536));
  app.add_option("--rounds", rounds, "sin: sin() calls per task")->check(CLI::Range(1, 100000000));
  return nytr::run_tool("polatsk-batch", app, argc, argv, common, [&]() -> int {
    polatsk::register_builtin_tasks();
    auto pool = polatsk::make_pool(
        {.threads = common.threads, .cluster = cluster, .blobs = nullptr, .keys = {}, .local_work = !no_local});
    std::vector<polatsk::BlobId> ids;
    if (kind == "blob")
      for (int k = 0; k < blobs; ++k) {
        std::vector<uint8_t> data(size_t(blob_kb) << 10);
        uint64_t z = uint64_t(k) * 0x9e3779b97f4a7c15ull + 1;
        for (auto& c : data) c = uint8_t((z = z * 6364136223846793005ull + 1442695040888963407ull) >> 56);
        ids.push_back(pool->blobs().put(std::move(data)));
      }
    uint64_t digest = 0;
    auto start = std::chrono::steady_clock::now();
    for (int b = 0; b < batches; ++b) {
      std::vector<polatsk::Task> list;
      list.reserve(size_t(tasks));
      for (int i = 0; i < tasks; ++i) {
        if (kind == "sin")
          list.push_back({"polatsk.sin", polatsk::TaskArgs::of(polatsk::SinArgs{0.001 * i + b, uint32_t(rounds)}), 0});
        else if (kind == "blob")
          list.push_back({"polatsk.blob",
                          polatsk::TaskArgs::of(polatsk::BlobArgs{ids[size_t(i % blobs)], uint64_t(i) + uint64_t(b),
                                                                  uint32_t(micros / 1000)}),
                          float(micros)});
        else
          list.push_back({"polatsk.spin",
                          polatsk::TaskArgs::of(
                              polatsk::SpinArgs{uint64_t(i) * 7919 + uint64_t(b), uint32_t(micros), uint32_t(bytes)}),
                          float(micros)});
      }
      std::vector<uint64_t> hashes(size_t(tasks), 0);
      std::vector<char> seen(size_t(tasks), 0);
      auto status = pool->run(std::move(list), [&](polatsk::TaskId id, std::vector<uint8_t> r) {
        if (seen[id]) throw nytr::RuntimeError("task " + std::to_string(id) + " delivered twice");
        seen[id] = 1;
        hashes[id] = nytr::hash_bytes(r.data(), r.size());
      });
      if (status != polatsk::RunStatus::completed) throw nytr::RuntimeError("batch cancelled");
      digest = nytr::hash_bytes(hashes.data(), hashes.size() * sizeof(uint64_t), digest);
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    double calls = double(tasks) * batches;
    std::printf("digest %s tasks %.0f seconds %.6f per_task_us %.3f tasks_per_s %.0f pool \"%s\"\n",
                nytr::hash_hex(digest).c_str(), calls, seconds, seconds / calls * 1e6, calls / seconds,
                pool->describe().c_str());
    return 0;
  });
}

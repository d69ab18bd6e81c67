#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "core/error.h"
#include "core/file.h"
#include "polatsk/interrupt.h"
#include "polatsk/pool.h"

using polatsk::Pool;
using polatsk::RunStatus;
using polatsk::Task;
using polatsk::TaskArgs;
using polatsk::TaskContext;
using polatsk::TaskId;

namespace {

struct IndexArgs {
  uint64_t index;
  int32_t fail_at = -1;  // throw when index == fail_at
  int32_t fail_kind = 0;
};

struct Echo {
  uint64_t index, task_id;
  int32_t worker;
};

std::vector<uint8_t> echo_task(TaskContext& ctx, const TaskArgs& a) {
  auto args = a.as<IndexArgs>();
  if (static_cast<int64_t>(args.index) == args.fail_at) {
    if (args.fail_kind == 0) throw nytr::InputError("scene.json", "/objects/3", "bad object");
    if (args.fail_kind == 1) throw std::logic_error("plain std exception");
    throw polatsk::Cancelled();
  }
  return polatsk::result_of(Echo{args.index, ctx.task_id(), ctx.worker_index()});
}
POLATSK_TASK("test.echo", echo_task);
POLATSK_TASK("test.empty", [](TaskContext&, const TaskArgs&) { return std::vector<uint8_t>{}; });

std::vector<Task> echo_tasks(size_t n, int fail_at = -1, int fail_kind = 0) {
  std::vector<Task> tasks;
  tasks.reserve(n);
  for (size_t i = 0; i < n; ++i) tasks.push_back({"test.echo", TaskArgs::of(IndexArgs{i, fail_at, fail_kind})});
  return tasks;
}

std::unique_ptr<Pool> pool_with(int threads) { return polatsk::make_pool({.threads = threads}); }

}  // namespace

// --- arguments ---------------------------------------------------------------------------------

TEST(polatsk_args, StaticLimit) {
  static_assert(polatsk::ArgRecord<IndexArgs>);
  static_assert(polatsk::ArgRecord<std::array<uint8_t, 512>>);
  static_assert(!polatsk::ArgRecord<std::array<uint8_t, 513>>);
  static_assert(!polatsk::ArgRecord<std::string>);  // not trivially copyable
  static_assert(polatsk::ArgRecord<polatsk::BlobId>);
  auto a = TaskArgs::of(std::array<uint8_t, 512>{});
  EXPECT_EQ(a.size(), 512u);
}

TEST(polatsk_args, RuntimeLimitAndSizeCheck) {
  std::vector<uint8_t> big(513, 7);
  EXPECT_THROW(TaskArgs::from_bytes(big), nytr::RuntimeError);
  auto ok = TaskArgs::from_bytes(big.data(), 512);
  EXPECT_EQ(ok.size(), 512u);
  EXPECT_EQ(ok.bytes()[511], 7);

  auto a = TaskArgs::of(IndexArgs{42, 3, 1});
  EXPECT_EQ(a.as<IndexArgs>().index, 42u);
  EXPECT_EQ(a.as<IndexArgs>().fail_at, 3);
  EXPECT_THROW(a.as<uint32_t>(), nytr::RuntimeError);
  auto b = TaskArgs::from_bytes(a.bytes());
  EXPECT_EQ(b.as<IndexArgs>().index, 42u);
}

TEST(polatsk_args, ResultHelpers) {
  auto r = polatsk::result_of(Echo{1, 2, 3});
  EXPECT_EQ(polatsk::result_as<Echo>(r).task_id, 2u);
  EXPECT_THROW(polatsk::result_as<uint64_t>(r), nytr::RuntimeError);
  std::vector<float> v{1, 2, 3};
  auto rv = polatsk::result_of_span(std::span<const float>(v));
  EXPECT_EQ(polatsk::result_as_vector<float>(rv), v);
  EXPECT_THROW(polatsk::result_as_vector<double>(std::vector<uint8_t>(5)), nytr::RuntimeError);
}

// --- registry ----------------------------------------------------------------------------------

TEST(polatsk_registry, FindsRegisteredAndListsThemOnUnknown) {
  EXPECT_TRUE(polatsk::has_task("test.echo"));
  EXPECT_TRUE(
      polatsk::register_task("test.runtime", [](TaskContext&, const TaskArgs&) { return std::vector<uint8_t>{1}; }));
  auto names = polatsk::task_names();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_NE(std::find(names.begin(), names.end(), "test.runtime"), names.end());
  try {
    polatsk::find_task("render.tyle");
    FAIL() << "expected an error";
  } catch (const nytr::RuntimeError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("unknown task 'render.tyle'"), std::string::npos) << m;
    EXPECT_NE(m.find("test.echo"), std::string::npos) << m;
    EXPECT_NE(m.find("test.runtime"), std::string::npos) << m;
  }
}

TEST(polatsk_registry, UnknownNameFailsTheBatchBeforeAnyWork) {
  auto pool = pool_with(2);
  auto tasks = echo_tasks(100);
  tasks[50].name = "no.such.task";
  int delivered = 0;
  EXPECT_THROW((void)pool->run(std::move(tasks), [&](TaskId, std::vector<uint8_t>) { ++delivered; }),
               nytr::RuntimeError);
  EXPECT_EQ(delivered, 0);
}

// --- running -----------------------------------------------------------------------------------

TEST(polatsk_pool, EveryTaskRunsOnceAndIsDeliveredOnce) {
  auto pool = pool_with(0);
  const size_t n = 10000;
  std::vector<std::atomic<int>> ran(n);
  std::vector<int> delivered(n, 0);
  std::atomic<int> in_callback{0};
  bool overlapped = false;
  std::vector<double> fractions;
  polatsk::register_task("test.count", [&ran](TaskContext& ctx, const TaskArgs& a) {
    ran[ctx.task_id()].fetch_add(1);
    return polatsk::result_of(a.as<IndexArgs>().index);
  });
  std::vector<Task> tasks;
  for (size_t i = 0; i < n; ++i) tasks.push_back({"test.count", TaskArgs::of(IndexArgs{i})});
  auto status = pool->run(
      std::move(tasks),
      [&](TaskId id, std::vector<uint8_t> r) {
        if (in_callback.fetch_add(1) != 0) overlapped = true;
        std::this_thread::yield();
        ASSERT_LT(id, n);
        EXPECT_EQ(polatsk::result_as<uint64_t>(r), id);
        ++delivered[id];
        in_callback.fetch_sub(1);
      },
      [&](double f, const std::string&) {
        if (in_callback.fetch_add(1) != 0) overlapped = true;  // never beside on_result or itself
        fractions.push_back(f);
        in_callback.fetch_sub(1);
        return true;
      });
  EXPECT_EQ(status, RunStatus::completed);
  EXPECT_FALSE(overlapped);
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(ran[i].load(), 1) << "task " << i;
    ASSERT_EQ(delivered[i], 1) << "task " << i;
  }
  ASSERT_FALSE(fractions.empty());
  EXPECT_EQ(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
}

TEST(polatsk_pool, TaskIdsAreSubmissionOrder) {
  auto pool = pool_with(0);
  for (int round = 0; round < 2; ++round) {
    std::map<TaskId, uint64_t> seen;
    auto status = pool->run(echo_tasks(500), [&](TaskId id, std::vector<uint8_t> r) {
      auto e = polatsk::result_as<Echo>(r);
      EXPECT_EQ(e.task_id, id);
      seen[id] = e.index;
    });
    EXPECT_EQ(status, RunStatus::completed);
    ASSERT_EQ(seen.size(), 500u);
    for (auto [id, index] : seen) EXPECT_EQ(id, index);  // task i carries record i and gets id i
  }
}

TEST(polatsk_pool, EmptyBatch) {
  auto pool = pool_with(2);
  EXPECT_EQ(pool->run({}, nullptr), RunStatus::completed);
}

TEST(polatsk_pool, FirstExceptionKeepsTypeAndExitCode) {
  auto pool = pool_with(0);
  std::atomic<int> delivered{0};
  try {
    (void)pool->run(echo_tasks(5000, 700, 0), [&](TaskId, std::vector<uint8_t>) { ++delivered; });
    FAIL() << "expected InputError";
  } catch (const nytr::InputError& e) {
    EXPECT_EQ(e.code(), nytr::ExitCode::bad_input);
    EXPECT_EQ(e.file(), "scene.json");
    EXPECT_EQ(e.where(), "/objects/3");
  }
  EXPECT_LT(delivered.load(), 5000);
  EXPECT_THROW((void)pool->run(echo_tasks(100, 10, 1), nullptr), std::logic_error);
  // The pool is usable after a failure.
  EXPECT_EQ(pool->run(echo_tasks(100), nullptr), RunStatus::completed);
}

TEST(polatsk_pool, ResultCallbackExceptionStopsTheBatch) {
  auto pool = pool_with(2);
  int calls = 0;
  try {
    (void)pool->run(echo_tasks(1000), [&](TaskId, std::vector<uint8_t>) {
      if (++calls == 10) throw nytr::OutputError("out.exr", "disk full");
    });
    FAIL() << "expected OutputError";
  } catch (const nytr::Error& e) {
    EXPECT_EQ(e.code(), nytr::ExitCode::output);
  }
  EXPECT_EQ(calls, 10);  // nothing delivered after the failure
}

TEST(polatsk_pool, CancelViaProgress) {
  auto pool = pool_with(0);
  const size_t n = 10000;
  std::vector<int> delivered(n, 0);
  size_t count = 0;
  auto status = pool->run(
      echo_tasks(n),
      [&](TaskId id, std::vector<uint8_t>) {
        ++delivered[id];
        ++count;
      },
      [&](double f, const std::string&) { return f < 0.1; });
  EXPECT_EQ(status, RunStatus::cancelled);
  EXPECT_GE(count, n / 10);
  EXPECT_LT(count, n);
  EXPECT_LE(*std::max_element(delivered.begin(), delivered.end()), 1);

  // Cancelled before the start: nothing runs.
  count = 0;
  status = pool->run(
      echo_tasks(100), [&](TaskId, std::vector<uint8_t>) { ++count; },
      [](double, const std::string&) { return false; });
  EXPECT_EQ(status, RunStatus::cancelled);
  EXPECT_EQ(count, 0u);
}

TEST(polatsk_pool, TaskThrowingCancelledCancelsAndIsNotDelivered) {
  auto pool = pool_with(2);
  std::set<TaskId> delivered;
  auto status = pool->run(echo_tasks(2000, 100, 2), [&](TaskId id, std::vector<uint8_t>) { delivered.insert(id); });
  EXPECT_EQ(status, RunStatus::cancelled);
  EXPECT_EQ(delivered.count(100), 0u);
  EXPECT_LT(delivered.size(), 2000u);
}

TEST(polatsk_pool, RunningTasksSeeCancellation) {
  auto pool = pool_with(2);
  std::atomic<int> saw{0};
  polatsk::register_task("test.long", [&saw](TaskContext& ctx, const TaskArgs&) {
    auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < until) {
      if (ctx.cancelled()) {
        ++saw;
        ctx.throw_if_cancelled();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return std::vector<uint8_t>{};
  });
  polatsk::register_task("test.fail_later", [](TaskContext&, const TaskArgs&) -> std::vector<uint8_t> {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // long enough for the others to start
    throw nytr::InputError("scene.json", "/film", "bad film");
  });
  std::vector<Task> tasks(3, Task{"test.long", {}});
  tasks.insert(tasks.begin(), Task{"test.fail_later", {}});
  auto start = std::chrono::steady_clock::now();
  EXPECT_THROW((void)pool->run(std::move(tasks), nullptr), nytr::InputError);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_GE(saw.load(), 1);
}

TEST(polatsk_pool, WorkerIndicesAreInRangeAndNeverShared) {
  for (int threads : {0, 1, 3}) {
    auto pool = pool_with(threads);
    if (threads > 0) {
      EXPECT_EQ(pool->worker_count(), threads);
    }
    ASSERT_GE(pool->worker_count(), 1);
    std::vector<std::atomic<bool>> busy(pool->worker_count());
    std::atomic<int> shared{0}, out_of_range{0};
    std::string name = "test.worker" + std::to_string(threads);
    polatsk::register_task(name, [&, n = pool->worker_count()](TaskContext& ctx, const TaskArgs&) {
      int w = ctx.worker_index();
      if (ctx.worker_count() != n || w < 0 || w >= n) {
        ++out_of_range;
        return std::vector<uint8_t>{};
      }
      if (busy[w].exchange(true)) ++shared;  // another running task holds this index
      std::this_thread::yield();
      busy[w].store(false);
      return polatsk::result_of(w);
    });
    std::set<int> seen;
    for (int round = 0; round < 2; ++round) {
      auto status = pool->run(std::vector<Task>(3000, Task{name, {}}),
                              [&](TaskId, std::vector<uint8_t> r) { seen.insert(polatsk::result_as<int>(r)); });
      EXPECT_EQ(status, RunStatus::completed);
    }
    EXPECT_EQ(out_of_range.load(), 0) << "threads=" << threads;
    EXPECT_EQ(shared.load(), 0) << "threads=" << threads;
    if (threads == 1) {
      EXPECT_EQ(seen, std::set<int>{0});
    }
  }
}

TEST(polatsk_pool, SingleThreadRunsEverything) {
  auto pool = pool_with(1);
  EXPECT_EQ(pool->worker_count(), 1);
  EXPECT_EQ(pool->describe(), "local, 1 thread");
  size_t count = 0;
  EXPECT_EQ(pool->run(echo_tasks(1000),
                      [&](TaskId, std::vector<uint8_t> r) {
                        EXPECT_EQ(polatsk::result_as<Echo>(r).worker, 0);
                        ++count;
                      }),
            RunStatus::completed);
  EXPECT_EQ(count, 1000u);
}

TEST(polatsk_pool, ParallelLoopInsideResultCallbackDoesNotDeadlock) {
  auto pool = pool_with(0);
  std::atomic<int> sum{0};
  EXPECT_EQ(
      pool->run(echo_tasks(300), [&](TaskId, std::vector<uint8_t>) { tbb::parallel_for(0, 8, [&](int) { ++sum; }); }),
      RunStatus::completed);
  EXPECT_EQ(sum.load(), 300 * 8);
}

TEST(polatsk_pool, Factory) {
  // A cluster off loopback needs keys; a malformed address is a usage error too.
  EXPECT_THROW(polatsk::make_pool({.cluster = "head:5555"}), nytr::UsageError);
  EXPECT_THROW(polatsk::make_pool({.cluster = "127.0.0.1"}), nytr::UsageError);
  EXPECT_THROW(polatsk::make_pool({.threads = -1}), nytr::UsageError);
  auto blobs = std::make_shared<polatsk::BlobStore>();
  auto pool = polatsk::make_pool({.threads = 2, .blobs = blobs});
  EXPECT_EQ(&pool->blobs(), blobs.get());
}

// --- blobs -------------------------------------------------------------------------------------

TEST(polatsk_blobs, PutGet) {
  polatsk::BlobStore store;
  std::vector<uint8_t> bytes{1, 2, 3, 4, 5};
  auto id = store.put(bytes);
  EXPECT_EQ(id.hex(), nytr::hash_hex(nytr::hash_bytes(bytes.data(), bytes.size())));
  EXPECT_EQ(id.hex().size(), 16u);
  EXPECT_EQ(polatsk::BlobId::from_hex(id.hex()), id);
  EXPECT_THROW(polatsk::BlobId::from_hex("xyz"), nytr::RuntimeError);
  EXPECT_EQ(*store.get(id), bytes);
  EXPECT_EQ(store.put(bytes.data(), bytes.size()), id);  // same content, stored once
  EXPECT_EQ(store.count(), 1u);
  EXPECT_EQ(store.total_bytes(), 5u);
  auto other = store.put(std::vector<uint8_t>{9});
  EXPECT_NE(other, id);
  EXPECT_THROW(store.get(polatsk::BlobId{12345}), nytr::RuntimeError);
  store.erase(id);
  EXPECT_FALSE(store.contains(id));
  EXPECT_EQ(store.total_bytes(), 1u);
}

TEST(polatsk_blobs, IdsListWhatIsHeld) {
  polatsk::BlobStore store;
  EXPECT_TRUE(store.ids().empty());
  auto a = store.put(std::vector<uint8_t>{1, 2});
  auto b = store.put(std::vector<uint8_t>{3});
  store.put(std::vector<uint8_t>{1, 2});
  auto ids = store.ids();
  std::sort(ids.begin(), ids.end());
  std::vector<polatsk::BlobId> want{a, b};
  std::sort(want.begin(), want.end());
  EXPECT_EQ(ids, want);
  store.erase(a);
  EXPECT_EQ(store.ids(), std::vector<polatsk::BlobId>{b});
}

TEST(polatsk_blobs, FetcherFillsMissesAndIsVerified) {
  polatsk::BlobStore remote, local;
  auto id = remote.put(std::vector<uint8_t>{4, 5, 6});
  int fetches = 0;
  local.set_fetcher([&](polatsk::BlobId want) {
    ++fetches;
    return remote.get(want);
  });
  EXPECT_EQ(*local.get(id), (std::vector<uint8_t>{4, 5, 6}));
  EXPECT_EQ(*local.get(id), (std::vector<uint8_t>{4, 5, 6}));
  EXPECT_EQ(fetches, 1);
  local.set_fetcher([](polatsk::BlobId) { return std::make_shared<const std::vector<uint8_t>>(1, 0); });
  EXPECT_THROW(local.get(polatsk::BlobId{77}), nytr::RuntimeError);
}

namespace {
struct Scene {
  std::vector<uint8_t> bytes;
};
}  // namespace

TEST(polatsk_blobs, MaterialiseOnceUnderConcurrency) {
  polatsk::BlobStore store;
  auto id = store.put(std::vector<uint8_t>(1000, 3));
  std::atomic<int> builds{0};
  auto build = [&](const std::vector<uint8_t>& b) {
    ++builds;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    return std::make_shared<const Scene>(Scene{b});
  };
  std::vector<std::shared_ptr<const Scene>> got(32);
  std::vector<std::thread> threads;
  for (int t = 0; t < 32; ++t) threads.emplace_back([&, t] { got[t] = store.materialise<Scene>(id, build); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(builds.load(), 1);
  for (auto& g : got) EXPECT_EQ(g.get(), got[0].get());
  EXPECT_EQ(got[0]->bytes.size(), 1000u);
  // Another type from the same blob is another object.
  auto size = store.materialise<size_t>(
      id, [](const std::vector<uint8_t>& b) { return std::make_shared<const size_t>(b.size()); });
  EXPECT_EQ(*size, 1000u);
  EXPECT_TRUE(store.has_materialised(id, typeid(Scene)));
}

TEST(polatsk_blobs, MaterialiseFromTasksWithNestedParallelBuild) {
  auto pool = pool_with(0);
  auto id = pool->blobs().put(std::vector<uint8_t>(4096, 1));
  static std::atomic<int> builds{0};
  builds = 0;
  polatsk::register_task("test.materialise", [](TaskContext& ctx, const TaskArgs& a) {
    auto scene = ctx.blobs().materialise<Scene>(a.as<polatsk::BlobId>(), [](const std::vector<uint8_t>& b) {
      ++builds;
      std::atomic<size_t> s{0};
      tbb::parallel_for(size_t(0), b.size(), [&](size_t i) { s += b[i]; });  // a build may be parallel itself
      return std::make_shared<const Scene>(Scene{std::vector<uint8_t>(s.load() % 256 + 1)});
    });
    return polatsk::result_of(scene->bytes.size());
  });
  std::vector<Task> tasks(2000, Task{"test.materialise", TaskArgs::of(id)});
  EXPECT_EQ(
      pool->run(std::move(tasks),
                [&](TaskId, std::vector<uint8_t> r) { EXPECT_EQ(polatsk::result_as<size_t>(r), 4096u % 256 + 1); }),
      RunStatus::completed);
  EXPECT_EQ(builds.load(), 1);
}

TEST(polatsk_blobs, PreSeededObjectIsNeverRebuilt) {
  polatsk::BlobStore store;
  auto id = store.put(std::vector<uint8_t>{1, 2});
  auto mine = std::make_shared<const Scene>(Scene{{7}});
  store.put_materialised(id, mine);
  auto got = store.materialise<Scene>(id, [](const std::vector<uint8_t>&) -> std::shared_ptr<const Scene> {
    ADD_FAILURE() << "rebuilt";
    return nullptr;
  });
  EXPECT_EQ(got.get(), mine.get());
}

TEST(polatsk_blobs, FailedBuildCachesNothing) {
  polatsk::BlobStore store;
  auto id = store.put(std::vector<uint8_t>{1});
  int calls = 0;
  auto build = [&](const std::vector<uint8_t>&) -> std::shared_ptr<const Scene> {
    if (++calls == 1) throw nytr::InputError("mesh.nyg", "byte 8", "truncated");
    return std::make_shared<const Scene>();
  };
  EXPECT_THROW(store.materialise<Scene>(id, build), nytr::InputError);
  EXPECT_NE(store.materialise<Scene>(id, build), nullptr);
  EXPECT_EQ(calls, 2);
  EXPECT_THROW(store.materialise<Scene>(polatsk::BlobId{1}, build), nytr::RuntimeError);  // no such blob
}

namespace {
std::vector<uint8_t> blob_of(uint8_t tag, size_t size) { return std::vector<uint8_t>(size, tag); }
}  // namespace

TEST(polatsk_blobs, UnboundedByDefault) {
  polatsk::BlobStore store;
  EXPECT_EQ(store.capacity(), 0u);
  for (uint8_t k = 0; k < 50; ++k) store.put(blob_of(k, 1000));
  EXPECT_EQ(store.count(), 50u);
  EXPECT_EQ(store.trim(), 0u);
  EXPECT_EQ(store.evictions(), 0u);
}

TEST(polatsk_blobs, BoundEvictsLeastRecentlyUsedFirst) {
  polatsk::BlobStore store;
  store.set_capacity(250);
  auto a = store.put(blob_of(1, 100));
  auto b = store.put(blob_of(2, 100));
  EXPECT_EQ(store.total_bytes(), 200u);
  auto c = store.put(blob_of(3, 100));  // 300 > 250: a, the oldest, goes
  EXPECT_FALSE(store.contains(a));
  EXPECT_TRUE(store.contains(b));
  EXPECT_TRUE(store.contains(c));
  EXPECT_EQ(store.total_bytes(), 200u);
  (void)store.get(b);  // b is now the most recent: c is the oldest
  auto d = store.put(blob_of(4, 100));
  EXPECT_FALSE(store.contains(c));
  EXPECT_TRUE(store.contains(b));
  EXPECT_TRUE(store.contains(d));
  // Using an object built from a blob counts as using the blob.
  auto n = store.materialise<size_t>(
      d, [](const std::vector<uint8_t>& bytes) { return std::make_shared<const size_t>(bytes.size()); });
  n.reset();
  (void)store.materialise<size_t>(b, [](const std::vector<uint8_t>& bytes) {
    return std::make_shared<const size_t>(bytes.size());
  });  // builds from b (a get: b most recent)
  (void)store.materialise<size_t>(d, [](const std::vector<uint8_t>&) -> std::shared_ptr<const size_t> {
    ADD_FAILURE() << "rebuilt";
    return nullptr;
  });  // already built: only a touch, d most recent
  auto e = store.put(blob_of(5, 100));
  EXPECT_FALSE(store.contains(b));
  EXPECT_FALSE(store.has_materialised(b, typeid(size_t)));  // its objects went with it
  EXPECT_TRUE(store.contains(d));
  EXPECT_TRUE(store.has_materialised(d, typeid(size_t)));
  EXPECT_TRUE(store.contains(e));
  EXPECT_EQ(store.evictions(), 3u);
  // Lowering the bound trims at once, oldest first.
  store.set_capacity(100);
  EXPECT_FALSE(store.contains(d));
  EXPECT_TRUE(store.contains(e));
  EXPECT_EQ(store.total_bytes(), 100u);
}

TEST(polatsk_blobs, BlobsInUseAreNeverEvicted) {
  polatsk::BlobStore store;
  store.set_capacity(150);
  auto a = store.put(blob_of(1, 100));
  polatsk::BlobStore::BytesPtr held = store.get(a);  // a running task holds the bytes of a
  auto b = store.put(blob_of(2, 100));               // over the bound, but a is in use and b is new
  EXPECT_TRUE(store.contains(a));
  EXPECT_TRUE(store.contains(b));
  EXPECT_EQ(store.total_bytes(), 200u);
  auto c = store.put(blob_of(3, 100));  // b goes, not a (older, but held)
  EXPECT_TRUE(store.contains(a));
  EXPECT_FALSE(store.contains(b));
  EXPECT_TRUE(store.contains(c));
  // An object built from a blob held by a task keeps the blob too.
  auto object = store.materialise<size_t>(
      c, [](const std::vector<uint8_t>& bytes) { return std::make_shared<const size_t>(bytes.size()); });
  auto d = store.put(blob_of(4, 100));  // a held, c's object held: the new blob is the only one over
  EXPECT_TRUE(store.contains(a));
  EXPECT_TRUE(store.contains(c));
  EXPECT_TRUE(store.contains(d));
  EXPECT_EQ(store.total_bytes(), 300u);
  // Released, they go at the next trim, least recently used first: a (held longest, used least
  // recently), then c; d, the most recent, fits.
  held.reset();
  object.reset();
  EXPECT_EQ(store.trim(), 200u);
  EXPECT_FALSE(store.contains(a));
  EXPECT_FALSE(store.contains(c));
  EXPECT_TRUE(store.contains(d));
  EXPECT_EQ(store.trim(), 0u);  // fits: nothing to do
  // Putting bytes the store already holds keeps them, even when they are the only ones that could go.
  auto held_d = store.get(d);
  auto e = store.put(blob_of(5, 100));
  auto held_e = store.get(e);
  held_d.reset();  // over the bound now, with d unused and e in use
  EXPECT_EQ(store.total_bytes(), 200u);
  EXPECT_EQ(store.put(blob_of(4, 100)), d);
  EXPECT_TRUE(store.contains(d));
  EXPECT_TRUE(store.contains(e));
  held_e.reset();
  EXPECT_EQ(store.trim(), 100u);  // e, used less recently than d
  EXPECT_TRUE(store.contains(d));
}

TEST(polatsk_blobs, EvictedBlobIsFetchedAgain) {
  polatsk::BlobStore client, node;
  node.set_capacity(1000);
  std::vector<polatsk::BlobId> ids;
  for (uint8_t k = 0; k < 3; ++k) ids.push_back(client.put(blob_of(k, 600)));
  std::map<uint64_t, int> fetches;
  node.set_fetcher([&](polatsk::BlobId want) {  // a copy, as one that came over the network
    ++fetches[want.hash];
    return std::make_shared<const std::vector<uint8_t>>(*client.get(want));
  });
  for (int round = 0; round < 2; ++round)
    for (uint8_t k = 0; k < 3; ++k) {
      auto bytes = node.get(ids[k]);  // each get of another blob evicts the one before
      EXPECT_EQ(*bytes, blob_of(k, 600));
    }
  for (auto id : ids) EXPECT_EQ(fetches[id.hash], 2) << id.hex();
  EXPECT_EQ(node.count(), 1u);
  EXPECT_EQ(node.evictions(), 5u);
}

TEST(polatsk_blobs, EvictionIsSafeUnderConcurrentUse) {
  polatsk::BlobStore client, node;
  node.set_capacity(3000);
  std::vector<polatsk::BlobId> ids;
  for (uint8_t k = 0; k < 8; ++k) ids.push_back(client.put(blob_of(k, 1000)));
  node.set_fetcher(
      [&](polatsk::BlobId want) { return std::make_shared<const std::vector<uint8_t>>(*client.get(want)); });
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 300; ++i) {
        size_t k = size_t(t * 31 + i * 7) % ids.size();
        {
          auto object = node.materialise<size_t>(ids[k], [](const std::vector<uint8_t>& bytes) {
            return std::make_shared<const size_t>(size_t(bytes[0]) * 100000 + bytes.size());
          });
          if (*object != k * 100000 + 1000) ++wrong;
        }
        node.trim();  // as a node does when a task ends
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_LE(node.total_bytes(), 3000u);
  EXPECT_GT(node.evictions(), 0u);
}

// --- interrupts --------------------------------------------------------------------------------

namespace {
volatile std::sig_atomic_t g_previous_handler_calls = 0;
extern "C" void previous_handler(int) { g_previous_handler_calls = g_previous_handler_calls + 1; }
}  // namespace

TEST(polatsk_interrupt, SignalStopsThePoolAndHandlersAreRestored) {
  struct sigaction mine {
  }, old_int{}, old_term{}, now{};
  mine.sa_handler = previous_handler;
  sigemptyset(&mine.sa_mask);
  sigaction(SIGINT, &mine, &old_int);
  sigaction(SIGTERM, &mine, &old_term);
  auto pool = pool_with(2);
  {
    polatsk::InterruptGuard guard;
    EXPECT_FALSE(guard.requested());
    polatsk::register_task("test.interrupt", [](TaskContext& ctx, const TaskArgs&) {
      if (ctx.task_id() == 50) std::raise(SIGTERM);
      // The tasks after the signal take a little time, so that the batch cannot finish before the
      // pool has seen the request (instantaneous tasks all finished first in 1 run of 7).
      if (ctx.task_id() > 50) std::this_thread::sleep_for(std::chrono::microseconds(200));
      return std::vector<uint8_t>{};
    });
    size_t count = 0;
    auto status =
        pool->run(std::vector<Task>(5000, Task{"test.interrupt", {}}), [&](TaskId, std::vector<uint8_t>) { ++count; });
    EXPECT_EQ(status, RunStatus::cancelled);
    EXPECT_TRUE(guard.requested());
    EXPECT_EQ(guard.signal(), SIGTERM);
    EXPECT_LT(count, 5000u);
    // Still set: a later batch does not start.
    EXPECT_EQ(pool->run(echo_tasks(10), nullptr), RunStatus::cancelled);
    EXPECT_EQ(g_previous_handler_calls, 0);
  }
  EXPECT_FALSE(polatsk::interrupt_requested());
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, &previous_handler);
  std::raise(SIGINT);
  EXPECT_EQ(g_previous_handler_calls, 1);
  EXPECT_EQ(pool->run(echo_tasks(10), nullptr), RunStatus::completed);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
}

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "core/math.h"
#include "core/progress.h"
#include "core/tool.h"

using namespace nytr;
namespace fs = std::filesystem;

TEST(Error, LocationAndExitCodes) {
  InputError e("scene.json", "/film/spp", "expected an integer");
  EXPECT_STREQ(e.what(), "scene.json:/film/spp: expected an integer");
  EXPECT_EQ(e.code(), ExitCode::bad_input);
  EXPECT_EQ(UsageError("x").code(), ExitCode::usage);
  EXPECT_EQ(OutputError("o.exr", "no").code(), ExitCode::output);
  EXPECT_EQ(RuntimeError("x").code(), ExitCode::runtime);
  EXPECT_EQ(format_location("f", "", "m"), "f: m");
}

TEST(AtomicOutput, CommitRenamesAndAbandonRemoves) {
  fs::path dir = fs::temp_directory_path() / "nytr_core_test";
  fs::create_directories(dir);
  std::string target = (dir / "out.txt").string();
  fs::remove(target);
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "hello";
    EXPECT_FALSE(fs::exists(target));
  }
  EXPECT_FALSE(fs::exists(target));  // abandoned: no file under the real name, no temp left
  for (auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "hello";
    out.commit();
  }
  EXPECT_EQ(read_file_text(target), "hello");
  EXPECT_THROW(AtomicOutput((dir / "missing" / "x").string()), OutputError);
  fs::remove_all(dir);
}

TEST(AtomicOutput, UnwritableDirectory) {
  // Works as root too: /proc refuses new files whatever the permission bits say, and a regular
  // file cannot be a directory.
  EXPECT_THROW(AtomicOutput("/proc/x.exr"), OutputError);
  fs::path f = fs::temp_directory_path() / "nytr_core_test_file";
  std::ofstream(f) << "x";
  EXPECT_THROW(AtomicOutput((f / "x.exr").string()), OutputError);
  fs::remove(f);
}

TEST(Files, PathsAndHashes) {
  EXPECT_EQ(file_extension("a/b/C.OBJ"), "obj");
  EXPECT_EQ(file_extension("noext"), "");
  EXPECT_EQ(parent_directory("file.json"), ".");
  EXPECT_EQ(resolve_path("/a/b", "c/../d.png"), "/a/b/d.png");
  EXPECT_EQ(resolve_path("/a/b", "/x.png"), "/x.png");
  EXPECT_EQ(hash_hex(hash_bytes("abc", 3)), hash_hex(hash_bytes("abc", 3)));
  EXPECT_NE(hash_bytes("abc", 3), hash_bytes("abd", 3));
  EXPECT_EQ(hash_hex(0x1234), "0000000000001234");
  EXPECT_THROW(read_file_bytes("/no/such/file"), InputError);
}

TEST(Progress, ScaledProgressMapsSubSteps) {
  double last = -1;
  ProgressFn parent = [&](double f, const std::string&) {
    last = f;
    return f < 0.9;
  };
  auto sub = scaled_progress(parent, 0.5, 1.0);
  EXPECT_TRUE(sub(0.5, "x"));
  EXPECT_DOUBLE_EQ(last, 0.75);
  EXPECT_FALSE(sub(1.0, "x"));  // cancellation passes through
}

TEST(Math, FrameIsOrthonormal) {
  for (Vec3 n : {Vec3(0, 0, 1), Vec3(0, 0, -1), glm::normalize(Vec3(1, 2, 3)), Vec3(1, 0, 0)}) {
    Frame f(n);
    EXPECT_NEAR(glm::dot(f.s, f.t), 0.f, 1e-6f);
    EXPECT_NEAR(glm::dot(f.s, f.n), 0.f, 1e-6f);
    EXPECT_NEAR(glm::length(f.s), 1.f, 1e-6f);
    Vec3 v(0.3f, -0.2f, 0.9f);
    Vec3 back = f.to_local(f.to_world(v));
    EXPECT_NEAR(back.x, v.x, 1e-6f);
    EXPECT_NEAR(back.z, v.z, 1e-6f);
  }
}

TEST(Tool, ExitCodes) {
  auto run = [](std::vector<std::string> args, std::function<int()> body) {
    CLI::App app;
    CommonOptions o;
    add_common_options(app, o);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    return run_tool("t", app, int(argv.size()), argv.data(), o, body);
  };
  EXPECT_EQ(run({"t"}, [] { return 0; }), 0);
  EXPECT_EQ(run({"t", "--bogus"}, [] { return 0; }), 2);
  EXPECT_EQ(run({"t"}, []() -> int { throw InputError("f", "1", "bad"); }), 3);
  EXPECT_EQ(run({"t"}, []() -> int { throw OutputError("f", "bad"); }), 4);
  EXPECT_EQ(run({"t"}, []() -> int { throw std::runtime_error("x"); }), 1);
  EXPECT_EQ(run({"t", "--help"}, [] { return 5; }), 0);
}

#include "core/mapped_file.h"

TEST(MappedFile, MapsCopiesAndRefuses) {
  fs::path f = fs::temp_directory_path() / "nytr_core_test_mapped";
  std::ofstream(f) << "hello bytes";
  MappedFile m = MappedFile::map(f.string());
  ASSERT_EQ(m.size(), 11u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(m.data()), m.size()), "hello bytes");
  MappedFile c = MappedFile::copy("abc", 3);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(c.data()) % 64, 0u);
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(c.data()[3], 0u);  // zero padding after the copy
  MappedFile moved = std::move(m);
  EXPECT_EQ(moved.size(), 11u);
  EXPECT_EQ(m.data(), nullptr);
  std::ofstream(f, std::ios::trunc).close();
  EXPECT_EQ(MappedFile::map(f.string()).size(), 0u);
  fs::remove(f);
  EXPECT_THROW(MappedFile::map(f.string()), InputError);
  EXPECT_THROW(MappedFile::map(fs::temp_directory_path().string()), InputError);  // a directory
}

#include "core/big_buffer.h"

TEST(BigBuffer, SmallAndBigBlocksHoldTheirData) {
  nytr::BigVector<uint32_t> small(100), big;
  for (uint32_t i = 0; i < 100; ++i) small[i] = i * 7;
  big.resize(nytr::kBigBufferMin / sizeof(uint32_t) + 5);  // above the threshold: a 2 MiB-aligned block
  EXPECT_EQ(reinterpret_cast<uintptr_t>(big.data()) % (uintptr_t(2) << 20), 0u);
  EXPECT_EQ(big.front(), 0u);  // value-initialised like any vector
  EXPECT_EQ(big.back(), 0u);
  for (size_t i = 0; i < big.size(); i += 4099) big[i] = uint32_t(i);
  big.resize(big.size() * 2, 9u);  // reallocation keeps the contents
  for (size_t i = 0; i < big.size() / 2; i += 4099) ASSERT_EQ(big[i], uint32_t(i));
  EXPECT_EQ(big.back(), 9u);
  for (uint32_t i = 0; i < 100; ++i) EXPECT_EQ(small[i], i * 7);
  EXPECT_THROW(nytr::BigBufferAllocator<double>().allocate(size_t(-1) / 4), std::bad_alloc);
}

#include "core/parallel.h"

TEST(Parallel, EveryIndexOnceWhateverTheThreads) {
  for (int threads : {0, 1, 3}) {
    for (int count : {0, 1, 15, 16, 17, 1000}) {
      std::vector<std::atomic<int>> seen(static_cast<size_t>(count));
      nytr::parallel_chunks(count, 16, threads, [&](int b, int e) {
        EXPECT_LT(b, e);
        EXPECT_LE(e - b, 16);
        for (int i = b; i < e; ++i) seen[size_t(i)]++;
      });
      for (int i = 0; i < count; ++i) ASSERT_EQ(seen[size_t(i)].load(), 1) << threads << " " << count << " " << i;
    }
  }
}

#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

TEST(Parallel, AThrowingBodyReachesTheCaller) {
  // The exception comes back to the caller (no std::terminate), whatever the thread count.
  for (int threads : {0, 1, 2}) {
    std::atomic<int> ran{0};
    EXPECT_THROW(nytr::parallel_chunks(1000, 4, threads,
                                       [&](int b, int) {
                                         ran++;
                                         if (b == 400) throw std::runtime_error("chunk 100");
                                       }),
                 std::runtime_error)
        << threads;
    EXPECT_GE(ran.load(), 1);
  }
}

TEST(Parallel, AtMostTheRequestedThreads) {
  for (int threads : {1, 2}) {
    std::mutex m;
    std::set<std::thread::id> ids;
    nytr::parallel_chunks(2000, 1, threads, [&](int, int) {
      std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    });
    EXPECT_LE(ids.size(), size_t(threads)) << threads;
    EXPECT_GE(ids.size(), 1u);
    if (threads == 1) {
      EXPECT_EQ(*ids.begin(), std::this_thread::get_id());
    }
  }
}

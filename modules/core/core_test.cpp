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

TEST(Progress, BarShowsElapsedTimeAndEta) {
  EXPECT_EQ(format_duration(0), "0:00");
  EXPECT_EQ(format_duration(65.4), "1:05");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(-1), "--:--");
  // A quarter done in 10 s: 30 s to go.
  std::string bar = progress_bar_text("rendering", 0.25, 10.0);
  EXPECT_EQ(bar, "rendering: [#######.......................]  25%  elapsed 0:10  ETA 0:30");
  // Too early to tell.
  EXPECT_NE(progress_bar_text("rendering", 0.0, 0.2).find("ETA --:--"), std::string::npos);
  EXPECT_NE(progress_bar_text("rendering", 0.5, 0.5).find("ETA --:--"), std::string::npos);
  EXPECT_NE(progress_bar_text("rendering", 1.0, 42.0).find("100%  elapsed 0:42  ETA 0:00"), std::string::npos);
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

TEST(Math, NormalizeDirectionKeepsUnitLengthAtEveryScale) {
  for (float scale : {1e-38f, 1e-30f, 1e-20f, 1e-3f, 1.f, 1e20f, 1e30f, 3e38f}) {
    for (Vec3 d : {Vec3(1, 2, 3), Vec3(-1, 0, 0), Vec3(0, 1e-3f, 1), Vec3(1, 1, 1)}) {
      Vec3 v = d * scale;
      if (v == Vec3(0.f) || !is_finite(v)) continue;  // (3 * 3e38 overflows, 1e-38 * 1e-3 underflows)
      ASSERT_TRUE(normalize_direction(v)) << scale;
      EXPECT_NEAR(glm::length(v), 1.f, 1e-6f) << scale;
      EXPECT_NEAR(glm::dot(v, glm::normalize(d)), 1.f, 1e-5f) << scale;
    }
  }
  Vec3 zero(0.f), nan(0.f, std::nanf(""), 1.f), inf(INFINITY, 0.f, 0.f);
  EXPECT_FALSE(normalize_direction(zero));
  EXPECT_FALSE(normalize_direction(nan));
  EXPECT_FALSE(normalize_direction(inf));
  Vec3 denormal(1e-45f, 0.f, 0.f);  // the smallest float still has a direction
  ASSERT_TRUE(normalize_direction(denormal));
  EXPECT_EQ(denormal, Vec3(1, 0, 0));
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

#include <mutex>
#include <set>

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

#if defined(__SSE__)
#include <xmmintrin.h>

TEST(Parallel, EveryChunkRunsInTheCallersFloatingPointEnvironment) {
  // With and without flush-to-zero / denormals-are-zero on the caller (parallel.h: Embree leaves
  // TBB's implicit arena flushing), each chunk sees the caller's MXCSR and computes as it would.
  const unsigned saved = _mm_getcsr();
  for (unsigned ftz_daz : {0u, 0x8040u}) {
    _mm_setcsr((saved & ~0x8040u) | ftz_daz);
    const unsigned caller = _mm_getcsr() & ~0x3fu;  // the control bits, not the sticky flags
    volatile float tiny = 1e-39f;                   // a denormal
    const float expected = tiny * 1.f;
    for (int threads : {1, 2, 3}) {
      std::atomic<int> wrong{0};
      nytr::parallel_chunks(64, 1, threads, [&](int, int) {
        if ((_mm_getcsr() & ~0x3fu) != caller || tiny * 1.f != expected) wrong++;
      });
      EXPECT_EQ(wrong.load(), 0) << "FTZ|DAZ " << ftz_daz << ", " << threads << " threads";
    }
  }
  _mm_setcsr(saved);
}
#endif

TEST(Parallel, TheChunksAreTheCallersWhateverTheThreads) {
  // [k*chunk, (k+1)*chunk), each once: what a body may rely on, never TBB's own split of the range.
  for (int threads : {1, 2, 3, 8}) {
    std::mutex m;
    std::set<std::pair<int, int>> chunks;
    nytr::parallel_chunks(1003, 10, threads, [&](int b, int e) {
      std::lock_guard<std::mutex> lock(m);
      EXPECT_TRUE(chunks.insert({b, e}).second) << b;
    });
    ASSERT_EQ(chunks.size(), 101u) << threads;
    int k = 0;
    for (const auto& [b, e] : chunks) {
      EXPECT_EQ(b, 10 * k) << threads;
      EXPECT_EQ(e, std::min(1003, 10 * (k + 1))) << threads;
      ++k;
    }
  }
}

// ---- hostile input (issue 16) ----------------------------------------------------------------------

#include <limits.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/json.h"

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("nytr_core_hostile_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(Files, HashOfAFileIsItsBytesHashStreamedInChunks) {
  fs::path d = scratch("hash");
  auto write = [&](const std::string& name, const std::vector<uint8_t>& b) {
    std::ofstream(d / name, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    return (d / name).string();
  };
  // 3.5 MiB: four reads of the 1 MiB chunk, the last one partial.
  std::vector<uint8_t> bytes(size_t(7) << 19);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t((i * 2654435761u) >> 13);
  const std::string f = write("f.bin", bytes);
  EXPECT_EQ(hash_file_hex(f), hash_hex(hash_bytes(bytes.data(), bytes.size())));
  bytes.back() ^= 1;
  EXPECT_NE(hash_file_hex(write("g.bin", bytes)), hash_file_hex(f));
  EXPECT_EQ(hash_file_hex(write("empty.bin", {})), hash_hex(hash_bytes(nullptr, 0)));
  EXPECT_THROW(hash_file_hex((d / "missing").string()), InputError);
  EXPECT_THROW(hash_file_hex(d.string()), InputError);  // a directory
  fs::remove_all(d);
}

TEST(Json, NestingNumbersAndSyntaxNameTheLineAndColumn) {
  EXPECT_EQ(parse_json(R"({"a": [1, 2, {"b": null}]})", "f.json")["a"][1], 2);
  std::string deep = "{\"x\":\n" + std::string(300, '[') + std::string(300, ']') + "}";
  EXPECT_EQ(error_of([&] { parse_json(deep, "f.json"); }),
            "f.json:line 2, column 256: JSON nested deeper than 256 arrays and objects");
  // Exactly the limit passes; brackets inside strings do not count.
  parse_json(std::string(256, '[') + std::string(256, ']'), "f.json");
  parse_json("[\"" + std::string(1000, '[') + "\\\"\"]", "f.json");
  EXPECT_EQ(error_of([&] {
              parse_json(std::string(100000, '[') + std::string(100000, ']'), "f");
            }).rfind("f:line 1, column 257: ", 0),
            0u);
  std::string e = error_of([] { parse_json("{\n  \"spp\": 1e400}", "s.json"); });
  EXPECT_EQ(e.rfind("s.json:line 2, column 10: number out of range", 0), 0u) << e;
  // The place is the number's, not an equal spelling in a string.
  e = error_of([] { parse_json("{\"n\": \"1e400\", \"a\": 1e400}", "s.json"); });
  EXPECT_EQ(e.rfind("s.json:line 1, column 21: number out of range", 0), 0u) << e;
  e = error_of([] { parse_json("[1e77777]", "s.json"); });
  EXPECT_EQ(e.rfind("s.json:line 1, column 2: number out of range", 0), 0u) << e;
  e = error_of([] { parse_json("[\"-1e400\", -1e400]", "s.json"); });
  EXPECT_EQ(e.rfind("s.json:line 1, column 12: number out of range", 0), 0u) << e;
  e = error_of([] { parse_json("{\"a\": [1, 2", "s.json"); });
  EXPECT_EQ(e.rfind("s.json:line 1, column ", 0), 0u) << e;
  EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
  EXPECT_EQ(text_position("ab\ncd", 4), "line 2, column 2");
  EXPECT_EQ(text_position("ab", 99), "line 1, column 3");
}

TEST(Files, InputsMustBeRegularFilesWithinTheirCap) {
  fs::path d = scratch("inputs");
  std::string f = (d / "a.txt").string(), fifo = (d / "p").string();
  std::ofstream(f) << "0123456789";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(check_input_file(f), 10u);
  EXPECT_EQ(read_file_text(f, 10), "0123456789");
  EXPECT_EQ(error_of([&] { read_file_text(f, 9); }),
            f + ": is 10 bytes, more than the limit of 9 bytes for this kind of file");
  EXPECT_EQ(error_of([&] { read_file_bytes(fifo); }), fifo + ": is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(error_of([&] { read_file_bytes(d.string()); }), d.string() + ": is a directory, not a regular file");
  EXPECT_EQ(error_of([] { read_file_bytes("/dev/zero"); }), "/dev/zero: is a character device, not a regular file");
  EXPECT_EQ(error_of([&] { MappedFile::map(fifo); }), fifo + ": is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(error_of([&] { read_file_bytes((d / "missing").string()); }), (d / "missing").string() + ": no such file");
  // A /proc file reports size 0 but has content: read to the end.
  EXPECT_FALSE(read_file_text("/proc/self/status").empty());
  fs::remove_all(d);
}

TEST(Files, OutputThatIsAnInputIsRefused) {
  fs::path d = scratch("same");
  std::string in = (d / "in.tif").string(), hard = (d / "hard.tif").string(), sym = (d / "sym.tif").string();
  std::ofstream(in) << "dem";
  fs::create_hard_link(in, hard);
  fs::create_symlink("in.tif", sym);
  EXPECT_EQ(
      error_of([&] {
        check_output_not_input(in, {"", in});
      }),
      "output '" + in + "' is the input '" + in + "': writing it would destroy the input; choose another output name");
  EXPECT_NE(error_of([&] { check_output_not_input(hard, {in}); }).find("(the same file through a link)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { check_output_not_input(sym, {in}); }).find("through a link"), std::string::npos);
  EXPECT_NE(error_of([&] { check_output_not_input(in, {sym}); }).find("through a link"), std::string::npos);
  EXPECT_EQ(error_of([&] { check_output_not_input((d / "new.nyh").string(), {in}); }), "");
  EXPECT_EQ(error_of([&] { check_output_not_input(in, {(d / "other").string()}); }), "");
  try {
    check_output_not_input(in, {in});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::usage);
  }
  EXPECT_EQ(error_of([] { check_output_extension("a/b.EXR", {"exr"}); }), "");
  EXPECT_EQ(error_of([] {
              check_output_extension("b.png", {"exr", "tif"}, "--geotiff");
            }),
            "--geotiff 'b.png': the output must be a .exr or .tif file");
  fs::remove_all(d);
}

TEST(AtomicOutput, TemporaryNamesStayWithinNameMax) {
  fs::path d = scratch("names");
  for (size_t n : {5u, 100u, 249u, 255u}) {
    std::string name = std::string(n - 4, 'x') + ".exr";
    AtomicOutput out((d / name).string());
    EXPECT_LE(fs::path(out.temp_path()).filename().string().size(), size_t(NAME_MAX));
    EXPECT_EQ(fs::path(out.temp_path()).extension(), ".exr");
    std::ofstream(out.temp_path()) << "x";
    out.commit();
    EXPECT_TRUE(fs::exists(d / name));
  }
  // Multi-byte UTF-8 is not cut inside a character.
  std::string utf8;
  for (int i = 0; i < 125; ++i) utf8 += "\xc3\xa9";  // é
  AtomicOutput u((d / (utf8 + ".exr")).string());
  std::string t = fs::path(u.temp_path()).filename().string();
  EXPECT_LE(t.size(), size_t(NAME_MAX));
  size_t stem_end = t.size() - 4;
  EXPECT_NE(static_cast<unsigned char>(t[stem_end - 1]), 0xc3u) << t;
  EXPECT_THROW(AtomicOutput((d / (std::string(256, 'y'))).string()), OutputError);
  fs::remove_all(d);
}

TEST(AtomicOutput, LeftoversOfDeadProcessesAreRemoved) {
  fs::path d = scratch("stale");
  std::string mine;
  {
    AtomicOutput out((d / "o.exr").string());
    mine = fs::path(out.temp_path()).filename().string();
    // The same name with the PID of a process that has ended.
    pid_t child = fork();
    if (child == 0) _exit(0);
    waitpid(child, nullptr, 0);
    std::string dead = mine;
    std::string pid = std::to_string(getpid());
    dead.replace(dead.find("-" + pid + "-"), pid.size() + 2, "-" + std::to_string(child) + "-");
    std::ofstream(d / dead) << "left by a crash";
    std::ofstream(d / ".nytr-other-host-1-0-o.exr") << "not ours to judge";
    EXPECT_EQ(remove_stale_temporaries(d.string()), 1);
    EXPECT_FALSE(fs::exists(d / dead));
    EXPECT_TRUE(fs::exists(out.temp_path()));  // a live process's temporary stays
    EXPECT_TRUE(fs::exists(d / ".nytr-other-host-1-0-o.exr"));
  }
  EXPECT_FALSE(fs::exists(d / mine));
  fs::remove_all(d);
}

TEST(AtomicOutput, SignalRemovesTemporariesAndInterruptStopsCommit) {
  fs::path d = scratch("signal");
  {
    AtomicOutput a((d / "a.exr").string());
    AtomicOutput b((d / "b.exr").string());
    remove_temporaries_now();
    EXPECT_FALSE(fs::exists(a.temp_path()));
    EXPECT_FALSE(fs::exists(b.temp_path()));
  }
  {
    AtomicOutput out((d / "c.exr").string());
    std::ofstream(out.temp_path()) << "x";
    note_interrupt_signal();  // SIGTERM during the final write
    EXPECT_THROW(out.commit(), RuntimeError);
    EXPECT_FALSE(fs::exists(out.temp_path()));
    EXPECT_FALSE(fs::exists(d / "c.exr"));
  }
  {
    AtomicOutput after((d / "d.exr").string());  // created after the signal: completes
    after.commit();
    EXPECT_TRUE(fs::exists(d / "d.exr"));
  }
  // The handler of install_signal_cleanup, in a child: SIGTERM removes its temporary and kills it.
  pid_t child = fork();
  if (child == 0) {
    install_signal_cleanup();
    AtomicOutput out((d / "e.exr").string());
    raise(SIGTERM);
    _exit(0);  // not reached
  }
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string(), "d.exr") << "left behind: " << e.path();
  fs::remove_all(d);
}

TEST(Tool, SizesAndNumbersParseWithoutOverflow) {
  int w = 0, h = 0;
  parse_size_option("640x480", "--size", 65536, &w, &h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  parse_size_option("65536x1", "--size", 65536, &w, &h);
  EXPECT_EQ(w, 65536);
  for (const char* bad : {"4294967328x32", "32x4294967328", "99999999999999999999x1", "0x8", "8x0", "-8x8", "8x8x", "8",
                          "x8", "65537x1", " 8x8", "8x+8", "8 x8", ""})
    EXPECT_THROW(parse_size_option(bad, "--size", 65536, &w, &h), UsageError) << bad;
  EXPECT_EQ(parse_float_list("1,-2.5,3e2", "--camera-pos", 3), (std::vector<float>{1.f, -2.5f, 300.f}));
  for (const char* bad : {"1e39,0,0", "nan,0,0", "inf,0,0", "1,2", "1,2,3,4", "1,,3", " 1,2,3", "1,2,3x", ""})
    EXPECT_THROW(parse_float_list(bad, "--camera-pos", 3), UsageError) << bad;
}

TEST(Tool, ThreadsAreBounded) {
  auto run = [](std::vector<std::string> args) {
    CLI::App app;
    CommonOptions o;
    add_common_options(app, o);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    return run_tool("t", app, int(argv.size()), argv.data(), o, [] { return 0; });
  };
  EXPECT_EQ(run({"t", "--threads", "1024"}), 0);
  EXPECT_EQ(run({"t", "--threads", "1025"}), 2);
  EXPECT_EQ(run({"t", "--threads", "100000"}), 2);
  EXPECT_EQ(run({"t", "--threads", "-1"}), 2);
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

// Tool test: runs the real nytr-idiff binary on small images made with the film module, compares
// its stdout with the stored reference (ref/) and checks the exit status of each verdict; plus
// the library function in-process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file.h"
#include "film/film.h"
#include "idiff_tool.h"
#include "tool_run.h"

namespace fs = std::filesystem;
using namespace nytr;

namespace {

class IdiffTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("nytr_idiff_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // a and b: 4x4, identical but for pixel (0, 0), whose red is 0.75 in b instead of 0.5;
    // pixel (3, 3) hits nothing in both (depth +inf). c: another size.
    write_image("a.exr", 4, 4, 0.5f);
    write_image("b.exr", 4, 4, 0.75f);
    write_image("c.exr", 4, 3, 0.5f);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  void write_image(const std::string& name, int w, int h, float red00) {
    film::Film f(film::FilmLayout{w, h, {}});
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        film::SampleRecord s;
        s.hit = !(x == 3 && y == 3);
        s.L = s.hit ? Color(x == 0 && y == 0 ? red00 : 0.5f, 0.5f, 0.5f) : Color(0.f);
        s.direct = s.L;
        s.alpha = s.hit ? 1.f : 0.f;
        s.depth = 2.f;
        s.object_id = uint32_t(x);
        f.add_sample(x, y, s);
      }
    f.write_exr(path(name), {"o0", "o1", "o2"}, {"m"}, {});
  }

  // Runs the binary with `args` (already quoted where needed) in the test directory.
  test::ToolRun run(const std::string& args) const {
    return test::run_command(test::shell_quote(NYTR_IDIFF_BINARY) + " " + args, dir_.string());
  }

  fs::path dir_;
};

}  // namespace

TEST_F(IdiffTest, MatchesStoredReference) {
  test::ToolRun r = run("a.exr b.exr --channels R,G,B,A,depth.Z,IndexOB.X --fail 0.01");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "");
  std::string ref = read_file_text(NYTR_IDIFF_REF_DIR "/basic.txt");
  EXPECT_EQ(r.out, ref);
}

TEST_F(IdiffTest, Verdicts) {
  test::ToolRun same = run("a.exr a.exr --fail 0");
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_EQ(same.err, "");
  EXPECT_NE(same.out.find("PASS"), std::string::npos);
  // Every channel of the film's layout is listed, once.
  EXPECT_NE(same.out.find("\nCryptoObject00.R "), std::string::npos);
  EXPECT_NE(same.out.find("\nIndexMA.X "), std::string::npos);

  test::ToolRun within = run("a.exr b.exr --fail 0.1");  // red RMSE is 0.0625
  EXPECT_EQ(within.code, 0) << within.err;
  test::ToolRun without = run("a.exr b.exr");  // no threshold: a report, exit 0
  EXPECT_EQ(without.code, 0);
  EXPECT_EQ(without.out.find("PASS"), std::string::npos);
  EXPECT_EQ(without.err, "");
}

TEST_F(IdiffTest, BadInputAndUsage) {
  test::ToolRun size = run("a.exr c.exr");
  EXPECT_EQ(size.code, 3);
  EXPECT_NE(size.err.find("c.exr: image size 4x3 differs from a.exr's 4x4"), std::string::npos) << size.err;
  EXPECT_EQ(size.out, "");
  EXPECT_EQ(run("a.exr missing.exr").code, 3);
  test::ToolRun channel = run("a.exr b.exr --channels R,Q");
  EXPECT_EQ(channel.code, 3);
  EXPECT_NE(channel.err.find("no channel 'Q'"), std::string::npos) << channel.err;
  EXPECT_EQ(run("a.exr").code, 2);
  EXPECT_EQ(run("a.exr b.exr --fail -1").code, 2);
  EXPECT_EQ(run("a.exr b.exr --bogus").code, 2);
  EXPECT_EQ(run("--help").code, 0);
}

TEST_F(IdiffTest, StatisticsInProcess) {
  film::ExrImage a = film::read_exr(path("a.exr")), b = film::read_exr(path("b.exr"));
  auto stats = tools::compare(a, "a.exr", b, "b.exr", {"R", "G", "depth.Z"});
  ASSERT_EQ(stats.size(), 3u);
  // One pixel of 16 differs by 0.25 (exact in float); the reference value there is 0.75.
  EXPECT_DOUBLE_EQ(stats[0].rmse, std::sqrt(0.0625 / 16));
  EXPECT_DOUBLE_EQ(stats[0].mae, 0.25 / 16);
  EXPECT_DOUBLE_EQ(stats[0].max_error, 0.25);
  EXPECT_DOUBLE_EQ(stats[0].rel_mse, 0.0625 / (0.5625 + 0.01) / 16);
  EXPECT_EQ(stats[1].rmse, 0.0);
  // depth.Z is +inf at the same pixel in both: equal, not an error.
  EXPECT_EQ(stats[2].rmse, 0.0);
  EXPECT_EQ(stats[2].nonfinite, 0u);

  // A value that is infinite in only one image makes the channel's error infinite.
  b.channels["depth.Z"][0] = std::numeric_limits<float>::infinity();
  auto inf = tools::compare(a, "a.exr", b, "b.exr", {"depth.Z"});
  EXPECT_EQ(inf[0].nonfinite, 1u);
  EXPECT_TRUE(std::isinf(inf[0].rmse));

  std::ostringstream out;
  tools::IdiffCommand o;
  o.a = path("a.exr");
  o.b = path("b.exr");
  o.fail_rmse = 0.01;
  EXPECT_EQ(tools::run_idiff(o, out), 1);
  EXPECT_NE(out.str().find("FAIL"), std::string::npos);
}

#include "irradiance/nyi.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "common/record_file.h"
#include "core/error.h"
#include "core/file.h"

using namespace nytr;
using namespace nytr::irradiance;
namespace fs = std::filesystem;

namespace {

std::vector<Record> sample_records(size_t n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Record> out;
  for (size_t i = 0; i < n; ++i) {
    Record r{};
    Vec3 nn = glm::normalize(Vec3(u(rng), u(rng), 1.f));
    for (int k = 0; k < 3; ++k) {
      r.p[k] = 10.f * u(rng);
      r.n[k] = nn[k];
      r.E[k] = 1.f + u(rng);
      for (int c = 0; c < 3; ++c) {
        r.rot[c][k] = u(rng);
        r.trans[c][k] = u(rng);
      }
    }
    r.radius = 0.5f + 0.25f * u(rng);
    out.push_back(r);
  }
  return out;
}

CacheInfo sample_info() { return {"scene.json", "00000000deadbeef", {{"accuracy", 0.2}}, ""}; }

void expect_refused(const std::vector<uint8_t>& b, const std::string& what) {
  try {
    CacheFile::from_memory(b.data(), b.size(), "t.nyi");
    ADD_FAILURE() << "accepted a file with " << what;
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("byte "), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Nyi, RoundTripThroughDisk) {
  std::vector<Record> r = sample_records(50);
  fs::path p = fs::temp_directory_path() / ("nyi_test_" + std::to_string(::getpid()) + ".nyi");
  write_cache(p.string(), r, sample_info());
  CacheFile f = CacheFile::open(p.string());
  ASSERT_EQ(f.size(), 50u);
  EXPECT_EQ(std::memcmp(f.records(), r.data(), r.size() * sizeof(Record)), 0);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.records()) % 64, 0u);
  EXPECT_EQ(f.info().scene, "scene.json");
  EXPECT_EQ(f.info().settings["accuracy"], 0.2);
  EXPECT_EQ(f.version(), kFormatVersion);
  EXPECT_NO_THROW(f.require_scene("00000000deadbeef"));
  EXPECT_THROW(f.require_scene("0000000000000001"), InputError);
  EXPECT_EQ(read_file_bytes(p.string()), encode_cache(r, sample_info()));
  fs::remove(p);
}

TEST(Nyi, RefusesDamagedFiles) {
  const std::vector<uint8_t> good = encode_cache(sample_records(8), sample_info());
  const uint64_t at = formats::load_u64(good.data() + 64);
  auto with = [&](size_t off, uint32_t v) {
    std::vector<uint8_t> b = good;
    std::memcpy(&b[off], &v, 4);
    return b;
  };
  expect_refused(with(1, 0), "a bad magic number");
  expect_refused(with(8, 9), "another version");
  expect_refused(with(24, 2), "two arrays");
  expect_refused(std::vector<uint8_t>(good.begin(), good.end() - 3), "a truncation");
  expect_refused(with(at + 36, 0), "a zero radius");
  expect_refused(with(at + 24, 0xbf800000u), "negative irradiance");
  expect_refused(with(at + 12, 0x40000000u), "a normal that is not unit");
  expect_refused(with(at + 48, 0x7f800000u), "an infinite gradient");
  float e = 1.25f;
  std::vector<uint8_t> b = good;
  std::memcpy(&b[at + 24], &e, 4);
  expect_refused(b, "changed irradiance (content hash)");
  EXPECT_THROW(write_cache("/nonexistent-dir/x.nyi", sample_records(1), sample_info()), OutputError);
  std::vector<Record> bad = sample_records(2);
  bad[1].radius = -1.f;
  EXPECT_THROW(encode_cache(bad, sample_info()), RuntimeError);
}

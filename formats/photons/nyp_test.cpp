#include "photons/nyp.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/record_file.h"
#include "core/error.h"
#include "core/file.h"

using namespace nytr;
using namespace nytr::photons;
namespace fs = std::filesystem;

namespace {

std::vector<Photon> random_photons(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Photon> out;
  for (size_t i = 0; i < n; ++i) {
    Vec3 d = glm::normalize(Vec3(u(rng), u(rng), 1.5f));
    // Some duplicated coordinates: ties must not break the tree.
    float x = i % 5 == 0 ? 0.25f : u(rng);
    out.push_back({{x, u(rng), 0.3f * u(rng)}, 2u << 8, {u(rng) + 1.f, 0.5f, 0.25f}, {d.x, d.y, d.z}});
  }
  return out;
}

PhotonMapInfo sample_info() { return {"scene.json", "00000000deadbeef", {{"photons", 100}}, 500, 900, "", nullptr}; }

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("nyp_test_" + std::to_string(::getpid()) + "_" + name);
}

void expect_refused(const std::vector<uint8_t>& b, const std::string& what) {
  try {
    PhotonMapFile::from_memory(b.data(), b.size(), "t.nyp");
    ADD_FAILURE() << "accepted a file with " << what;
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("byte "), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "t.nyp");
  }
}

}  // namespace

TEST(Nyp, LeftSubtreeSizeIsThatOfACompleteTree) {
  // Brute force: a complete tree in heap order; count the nodes under index 1.
  for (size_t n = 1; n < 300; ++n) {
    size_t count = 0;
    std::vector<size_t> stack;
    if (n > 1) stack.push_back(1);
    while (!stack.empty()) {
      size_t i = stack.back();
      stack.pop_back();
      ++count;
      if (2 * i + 1 < n) stack.push_back(2 * i + 1);
      if (2 * i + 2 < n) stack.push_back(2 * i + 2);
    }
    EXPECT_EQ(left_subtree_size(n), count) << n;
  }
}

// The parallel build (subtrees below the top levels on several threads) is the serial tree, byte for
// byte; ties on the split axis included (a grid of equal coordinates).
TEST(Nyp, KdTreeIsTheSameForAnyThreadCount) {
  for (size_t n : {size_t(70000), size_t(200003)}) {
    std::vector<Photon> p = random_photons(n, uint32_t(n));
    for (size_t i = 0; i < n; i += 3) p[i].p[0] = float(i % 7);  // many equal x coordinates
    std::vector<Photon> serial = p, two = p, all = p;
    build_kdtree(serial, 1);
    build_kdtree(two, 2);
    build_kdtree(all, 0);
    ASSERT_EQ(serial.size(), n);
    EXPECT_EQ(std::memcmp(serial.data(), two.data(), n * sizeof(Photon)), 0) << n;
    EXPECT_EQ(std::memcmp(serial.data(), all.data(), n * sizeof(Photon)), 0) << n;
  }
}

TEST(Nyp, KdTreeQueriesAgreeWithLinearScan) {
  for (size_t n : {size_t(1), size_t(2), size_t(3), size_t(17), size_t(1000)}) {
    std::vector<Photon> p = random_photons(n, uint32_t(n));
    std::vector<Photon> original = p;
    build_kdtree(p);
    ASSERT_EQ(p.size(), n);
    PhotonTree t(p.data(), p.size());
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.2f, 1.2f);
    std::vector<Neighbour> knn;
    for (int q = 0; q < 50; ++q) {
      Vec3 x(u(rng), u(rng), 0.3f * u(rng));
      std::vector<float> d2;
      for (const Photon& ph : p) d2.push_back(glm::dot(ph.position() - x, ph.position() - x));
      std::vector<float> sorted = d2;
      std::sort(sorted.begin(), sorted.end());
      for (size_t k : {size_t(1), size_t(8), size_t(50)}) {
        t.k_nearest(x, k, kInfinity, knn);
        ASSERT_EQ(knn.size(), std::min(k, n));
        for (size_t i = 0; i < knn.size(); ++i) EXPECT_EQ(knn[i].dist2, sorted[i]);
      }
      // Bounded search: only photons inside the radius.
      t.k_nearest(x, 50, 0.1f, knn);
      EXPECT_EQ(knn.size(),
                std::min<size_t>(50, size_t(std::count_if(d2.begin(), d2.end(), [](float d) { return d < 0.1f; }))));
      size_t found = 0;
      t.within(x, 0.2f, [&](uint32_t i, float dd) {
        EXPECT_LE(dd, 0.2f);
        EXPECT_EQ(dd, d2[i]);
        ++found;
      });
      EXPECT_EQ(found, size_t(std::count_if(d2.begin(), d2.end(), [](float d) { return d <= 0.2f; })));
    }
    // A permutation of the input.
    auto key = [](const Photon& a, const Photon& b) { return std::memcmp(&a, &b, 12) < 0; };
    for (Photon& ph : original) ph.flags &= ~3u;
    std::vector<Photon> stripped = p;
    for (Photon& ph : stripped) ph.flags &= ~3u;
    std::sort(original.begin(), original.end(), key);
    std::sort(stripped.begin(), stripped.end(), key);
    EXPECT_EQ(std::memcmp(original.data(), stripped.data(), n * sizeof(Photon)), 0);
  }
}

TEST(Nyp, RoundTripThroughDisk) {
  std::vector<Photon> g = random_photons(300, 1), c = random_photons(40, 2);
  build_kdtree(g);
  build_kdtree(c);
  fs::path p = temp("round.nyp");
  write_photon_map(p.string(), g, c, sample_info());
  PhotonMapFile f = PhotonMapFile::open(p.string());
  ASSERT_EQ(f.global().size(), 300u);
  ASSERT_EQ(f.caustic().size(), 40u);
  EXPECT_EQ(std::memcmp(f.global().data(), g.data(), g.size() * sizeof(Photon)), 0);
  EXPECT_EQ(std::memcmp(f.caustic().data(), c.data(), c.size() * sizeof(Photon)), 0);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.global().data()) % 64, 0u);  // in place, aligned
  EXPECT_EQ(f.info().scene, "scene.json");
  EXPECT_EQ(f.info().emitted_global, 500u);
  EXPECT_EQ(f.info().emitted_caustic, 900u);
  EXPECT_EQ(f.info().settings["photons"], 100);
  EXPECT_FALSE(f.info().tool_version.empty());
  EXPECT_NO_THROW(f.require_scene("00000000deadbeef"));
  try {
    f.require_scene("1111111111111111");
    ADD_FAILURE() << "accepted a photon map of another scene";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("another scene"), std::string::npos);
  }
  // Same input, same bytes.
  EXPECT_EQ(read_file_bytes(p.string()), encode_photon_map(g, c, sample_info()));
  fs::remove(p);
}

TEST(Nyp, EmptyMapsAreValid) {
  std::vector<uint8_t> b = encode_photon_map({}, {}, sample_info());
  PhotonMapFile f = PhotonMapFile::from_memory(b.data(), b.size());
  EXPECT_EQ(f.global().size(), 0u);
  std::vector<Neighbour> knn;
  f.global().k_nearest(Vec3(0.f), 3, kInfinity, knn);
  EXPECT_TRUE(knn.empty());
}

TEST(Nyp, RefusesDamagedFiles) {
  std::vector<Photon> g = random_photons(30, 3);
  build_kdtree(g);
  const std::vector<uint8_t> good = encode_photon_map(g, {}, sample_info());
  const uint64_t arrays = formats::load_u64(good.data() + 64);
  auto with = [&](size_t at, uint32_t v) {
    std::vector<uint8_t> b = good;
    std::memcpy(&b[at], &v, 4);
    return b;
  };
  expect_refused(with(0, 0x1234), "a bad magic number");
  expect_refused(with(8, 1), "version 1 (no irradiance records)");
  expect_refused(with(8, 3), "another version");
  expect_refused(with(28, 44), "another record size");
  expect_refused(std::vector<uint8_t>(good.begin(), good.end() - 1), "a truncation");
  expect_refused(std::vector<uint8_t>(good.begin(), good.begin() + 40), "a truncated header");
  // A changed power: still a valid photon, caught by the content hash (corruption).
  float power = 7.f;
  std::vector<uint8_t> b = good;
  std::memcpy(&b[arrays + 16], &power, 4);
  expect_refused(b, "a corrupted photon");
  expect_refused(with(arrays + 16, 0x7fc00000u), "a NaN power");
  expect_refused(with(arrays + 12, 0xff00ffu), "unknown flag bits");
  // Metadata that is not JSON.
  const uint64_t meta = formats::load_u64(good.data() + 32);
  b = good;
  b[meta] = '[';
  expect_refused(b, "metadata that is not an object");
}

TEST(Nyp, RefusesArraysThatAreNotAKdTree) {
  std::vector<Photon> g = random_photons(30, 4);
  build_kdtree(g);
  std::swap(g[1], g[2]);  // the root's children exchanged: both on the wrong side of its plane
  PhotonMapInfo info = sample_info();
  EXPECT_THROW(encode_photon_map(g, {}, info), RuntimeError);  // the writer refuses it
  // The same bytes written around the writer's check are refused by the reader.
  nlohmann::json meta = {
      {"scene", "s"},
      {"scene_key", "00000000deadbeef"},
      {"settings", nlohmann::json::object()},
      {"emitted_global", 30},
      {"emitted_caustic", 0},
      {"tool_version", "t"},
      {"content_hash",
       hash_hex(hash_bytes(nullptr, 0, hash_bytes(nullptr, 0, hash_bytes(g.data(), g.size() * sizeof(Photon)))))}};
  const uint8_t magic[8] = {0x89, 'N', 'Y', 'P', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> b = formats::encode_record_file(magic, kFormatVersion, sizeof(Photon),
                                                       {{g.data(), g.size()}, {nullptr, 0}, {nullptr, 0}}, meta);
  expect_refused(b, "a broken kd-tree");
  PhotonMapInfo ok = info;
  std::swap(g[1], g[2]);
  EXPECT_NO_THROW(encode_photon_map(g, {}, ok));
}

TEST(Nyp, UnwritableOutputIsAnOutputError) {
  std::vector<Photon> g = random_photons(3, 4);
  build_kdtree(g);
  EXPECT_THROW(write_photon_map("/nonexistent-dir/x.nyp", g, {}, sample_info()), OutputError);
}

// Christensen's irradiance records (version 2): written, read back in place, and refused without
// their settings, with bad settings, with bounce bits, or more of them than global photons.
TEST(Nyp, IrradianceRecordsRoundTripAndAreChecked) {
  std::vector<Photon> g = random_photons(60, 5), r = random_photons(12, 6);
  for (Photon& p : r) p.flags = 0;
  build_kdtree(g);
  build_kdtree(r);
  PhotonMapInfo info = sample_info();
  info.irradiance = {{"stride", 4}, {"k", 50}, {"max_radius", 0.25}, {"density_filter", "cone"}};
  const std::vector<uint8_t> good = encode_photon_map(g, {}, info, r);
  PhotonMapFile f = PhotonMapFile::from_memory(good.data(), good.size());
  ASSERT_EQ(f.irradiance().size(), 12u);
  EXPECT_EQ(std::memcmp(f.irradiance().data(), r.data(), r.size() * sizeof(Photon)), 0);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.irradiance().data()) % 64, 0u);
  EXPECT_EQ(f.info().irradiance["k"], 50);
  EXPECT_EQ(f.version(), 2u);
  // Without records the settings are optional and the array empty.
  const std::vector<uint8_t> none = encode_photon_map(g, {}, sample_info());
  EXPECT_EQ(PhotonMapFile::from_memory(none.data(), none.size()).irradiance().size(), 0u);

  EXPECT_THROW(encode_photon_map(g, {}, sample_info(), r), RuntimeError) << "records without their settings";
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"stride", 0}, {"k", -1}, {"max_radius", 0}, {"density_filter", "gauss"}}) {
    PhotonMapInfo bad = info;
    bad.irradiance[key] = value;
    EXPECT_THROW(encode_photon_map(g, {}, bad, r), RuntimeError) << key << " = " << value.dump();
  }
  std::vector<Photon> bounced = r;
  bounced[0].flags |= 1u << 8;
  EXPECT_THROW(encode_photon_map(g, {}, info, bounced), RuntimeError) << "a record with bounce bits";
  std::vector<Photon> few = random_photons(5, 7);
  build_kdtree(few);
  EXPECT_THROW(encode_photon_map(few, {}, info, r), RuntimeError) << "more records than photons";
  // A flipped bit in a record's irradiance: the content hash.
  const uint64_t records = formats::load_u64(good.data() + 64 + 2 * 16);
  std::vector<uint8_t> b = good;
  b[records + 17] ^= 0x10;
  expect_refused(b, "a corrupted record");
}

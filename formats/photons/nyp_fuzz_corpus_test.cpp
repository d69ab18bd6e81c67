// Runs nyp_fuzz's entry point over the committed seed corpus (tests/fuzz/corpus/nyp_fuzz/*.nyp, the seeds the
// libFuzzer target starts from) and over thousands of mutated and truncated copies of them, so the
// reader is fuzzed a little on every ctest run even when libFuzzer is not built. A crash, a sanitizer
// report or any exception other than InputError fails the test.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.h"
#include "core/file.h"
#include "photons/nyp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

using namespace nytr;
using namespace nytr::photons;
namespace fs = std::filesystem;

namespace {

fs::path corpus_dir() {
  const char* src = std::getenv("NYTR_SOURCE_DIR");
  return fs::path(src ? src : ".") / "tests/fuzz/corpus/nyp_fuzz";
}

// The seeds as the committed corpus holds them (regenerate with NYTR_WRITE_CORPUS=1).
std::vector<std::vector<uint8_t>> make_seeds() {
  std::vector<std::vector<uint8_t>> seeds;
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (size_t n : {size_t(1), size_t(7), size_t(24)}) {
    std::vector<Photon> g, c;
    for (size_t i = 0; i < n; ++i) {
      Vec3 d = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(0.f, 0.f, 2.f));
      Photon p{{u(rng), u(rng), u(rng)}, 1u << 8, {0.1f, 0.2f, 0.3f}, {d.x, d.y, d.z}};
      (i % 3 ? g : c).push_back(p);
    }
    build_kdtree(g);
    build_kdtree(c);
    PhotonMapInfo info{"seed.json", "0123456789abcdef", {{"photons", n}}, n, n, "", nullptr};
    seeds.push_back(encode_photon_map(g, c, info));
  }
  // With irradiance records (version 2's third array): every other global photon, its normal.
  std::vector<Photon> g, r;
  for (size_t i = 0; i < 16; ++i) {
    Vec3 d = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(0.f, 2.f, 0.f));
    g.push_back(Photon{{u(rng), 0.f, u(rng)}, 1u << 8, {0.1f, 0.1f, 0.1f}, {d.x, d.y, d.z}});
    if (i % 2 == 0)
      r.push_back(Photon{{g.back().p[0], g.back().p[1], g.back().p[2]}, 0u, {0.5f, 0.4f, 0.3f}, {0.f, 1.f, 0.f}});
  }
  build_kdtree(g);
  build_kdtree(r);
  PhotonMapInfo info{"seed.json", "0123456789abcdef", {{"photons", 16}}, 16, 0, "", nullptr};
  info.irradiance = {{"stride", 2}, {"k", 8}, {"max_radius", 0.5}, {"density_filter", "box"}};
  seeds.push_back(encode_photon_map(g, {}, info, r));
  return seeds;
}

}  // namespace

TEST(NypFuzzCorpus, CommittedSeedsOpen) {
  std::vector<std::vector<uint8_t>> seeds = make_seeds();
  if (std::getenv("NYTR_WRITE_CORPUS")) {
    fs::create_directories(corpus_dir());
    for (size_t i = 0; i < seeds.size(); ++i) {
      std::ofstream f(corpus_dir() / ("seed" + std::to_string(i) + ".nyp"), std::ios::binary);
      f.write(reinterpret_cast<const char*>(seeds[i].data()), std::streamsize(seeds[i].size()));
    }
  }
  int n = 0;
  for (const auto& e : fs::directory_iterator(corpus_dir())) {
    PhotonMapFile f = PhotonMapFile::open(e.path().string());
    EXPECT_GT(f.global().size() + f.caustic().size() + f.irradiance().size(), 0u);
    ++n;
  }
  EXPECT_GE(n, 3);
}

TEST(NypFuzzCorpus, MutatedFilesOpenOrThrowInputError) {
  std::mt19937 rng(12345);
  std::vector<std::vector<uint8_t>> seeds;
  for (const auto& e : fs::directory_iterator(corpus_dir())) seeds.push_back(read_file_bytes(e.path().string()));
  ASSERT_FALSE(seeds.empty());
  int total = 0;
  const uint32_t interesting[] = {0, 1, 0x7fffffff, 0x80000000, 0xffffffff, 64, 0x7fc00000, 0x7f800000, 3};
  for (const auto& seed : seeds) {
    for (size_t n = 0; n <= seed.size(); ++n, ++total) EXPECT_NO_THROW(LLVMFuzzerTestOneInput(seed.data(), n));
    for (int iter = 0; iter < 3000; ++iter, ++total) {
      std::vector<uint8_t> b = seed;
      int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits && !b.empty(); ++e) {
        size_t at = rng() % b.size();
        switch (rng() % 4) {
          case 0:
            b[at] ^= uint8_t(1u << (rng() % 8));
            break;
          case 1:
            b[at] = uint8_t(rng());
            break;
          case 2: {
            uint32_t v = interesting[rng() % std::size(interesting)];
            at &= ~size_t(3);
            if (at + 4 <= b.size()) std::memcpy(&b[at], &v, 4);
            break;
          }
          case 3:
            b.resize(rng() % (b.size() + 1));
            break;
        }
      }
      EXPECT_NO_THROW(LLVMFuzzerTestOneInput(b.data(), b.size()));
    }
  }
  EXPECT_GT(total, 9000);
}

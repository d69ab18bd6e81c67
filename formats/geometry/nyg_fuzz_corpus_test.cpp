// Runs nyg_fuzz's entry point over thousands of mutated and truncated copies of valid files, so
// the reader is fuzzed a little on every ctest run even when libFuzzer is not built. A crash, a
// sanitizer report or any exception other than InputError fails the test.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.h"
#include "geometry/nyg.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

using namespace nytr::geometry;

namespace {

MeshData seed_mesh(std::mt19937& rng, bool attributes) {
  MeshData m;
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  const uint32_t nv = 6, nt = 5;
  for (uint32_t i = 0; i < 3 * nv; ++i) m.positions.push_back(u(rng));
  if (attributes) {
    for (uint32_t i = 0; i < 3 * nv; ++i) m.normals.push_back(u(rng));
    for (uint32_t i = 0; i < 2 * nv; ++i) m.uvs.push_back(u(rng));
  }
  for (uint32_t t = 0; t < nt; ++t) {
    m.indices.insert(m.indices.end(), {t, t + 1, (t + 2) % nv});
    m.triangle_object.push_back(t % 2);
    m.triangle_material.push_back(t % 3 == 0);
  }
  m.object_names = {"a", "b"};
  m.materials = {{"m0", R"({"nodes":{"x":{"type":"lambert","color":0.5}},"output":"x"})"},
                 {"m1", R"({"nodes":{"e":{"type":"emission","color":[1,1,1],"strength":2}},"output":"e"})"}};
  m.source_path = "seed.obj";
  m.source_hash = "00000000deadbeef";
  m.settings_json = R"({"crease_angle":30})";
  return m;
}

}  // namespace

TEST(NygFuzzCorpus, MutatedFilesOpenOrThrowInputError) {
  std::mt19937 rng(12345);
  std::vector<std::vector<uint8_t>> seeds = {encode_geometry(seed_mesh(rng, true)),
                                             encode_geometry(seed_mesh(rng, false))};
  int accepted = 0, total = 0;
  for (const auto& seed : seeds) {
    // Every truncation.
    for (size_t n = 0; n <= seed.size(); ++n, ++total) EXPECT_NO_THROW(LLVMFuzzerTestOneInput(seed.data(), n));
    // Random byte mutations: flips, random bytes, interesting 32-bit values, splices.
    const uint32_t interesting[] = {0,          1,  0x7fffffff,           0x80000000,
                                    0xffffffff, 64, 0x7fc00000 /* NaN */, 0x7f800000 /* inf */};
    for (int iter = 0; iter < 6000; ++iter, ++total) {
      std::vector<uint8_t> b = seed;
      int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits; ++e) {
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
        if (b.empty()) break;
      }
      EXPECT_NO_THROW(LLVMFuzzerTestOneInput(b.data(), b.size()));
      try {
        GeometryFile::from_memory(b.data(), b.size());
        ++accepted;
      } catch (const nytr::InputError&) {
      }
    }
  }
  // Some mutations hit bytes that do not matter (padding, float values): those files still open.
  EXPECT_GT(accepted, 0);
  EXPECT_GT(total, 12000);
}

TEST(NygFuzzCorpus, TruncatedFilesOnDiskThroughMmap) {
  std::mt19937 rng(7);
  std::vector<uint8_t> seed = encode_geometry(seed_mesh(rng, true));
  std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("nyg_trunc_" + std::to_string(::getpid()) + ".nyg");
  for (size_t n : {size_t(0), size_t(1), size_t(63), size_t(64), size_t(200), seed.size() / 2, seed.size() - 1}) {
    {
      std::ofstream f(p, std::ios::binary | std::ios::trunc);
      f.write(reinterpret_cast<const char*>(seed.data()), std::streamsize(n));
    }
    try {
      GeometryFile::open(p.string());
      ADD_FAILURE() << "opened a file truncated to " << n << " bytes";
    } catch (const nytr::InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_NE(e.where().find("byte "), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(p);
}

#include "heightmap/nyh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include "core/error.h"
#include "core/tool.h"

namespace fs = std::filesystem;
using namespace nytr;
using namespace nytr::heightmap;

namespace {

HeightmapData sample_data(uint32_t w = 7, uint32_t h = 5, bool holes = true) {
  HeightmapData d;
  d.width = w;
  d.height = h;
  d.heights.resize(uint64_t(w) * h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      d.heights[uint64_t(y) * w + x] = 100.f + 3.f * x - 2.f * y + 0.25f * float(x * y % 3);
  if (holes) {
    d.nodata.assign(mask_bytes(uint64_t(w) * h), 0);
    set_nodata(d.nodata, 0);
    set_nodata(d.nodata, uint64_t(2) * w + 3);
    d.heights[uint64_t(2) * w + 3] = std::numeric_limits<float>::quiet_NaN();  // the writer patches it
  }
  d.tile_level = 2;
  d.geo.spacing_x_m = 27.5;
  d.geo.spacing_y_m = 30.9;
  d.geo.exaggeration = 2;
  d.geo.origin_x = 7.25;
  d.geo.origin_y = 46.5;
  d.geo.step_x = d.geo.step_y = 1.0 / 3600;
  d.geo.geographic = true;
  d.geo.pixel_is_point = true;
  d.geo.crs_wkt = "GEOGCS[\"WGS 84\"]";
  d.source_path = "/data/dem.tif";
  d.source_hash = "0123456789abcdef";
  d.settings_json = R"({"tool":"test"})";
  return d;
}

struct Located {
  uint64_t offset, entry;
};
Located locate(const std::vector<uint8_t>& bytes, const std::string& name) {
  HeightmapFile f = HeightmapFile::from_memory(bytes.data(), bytes.size());
  for (size_t i = 0; i < f.sections().size(); ++i)
    if (f.sections()[i].name == name) return {f.sections()[i].offset, 64 + 32 * i};
  throw std::runtime_error("no section " + name);
}

template <class T>
void poke(std::vector<uint8_t>& bytes, uint64_t at, T value) {
  ASSERT_LE(at + sizeof(T), bytes.size());
  std::memcpy(bytes.data() + at, &value, sizeof(T));
}

void expect_refused(const std::vector<uint8_t>& bytes, const std::string& where, const std::string& message) {
  try {
    HeightmapFile::from_memory(bytes.data(), bytes.size(), "bad.nyh");
    FAIL() << "accepted a file that should fail with '" << message << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.nyh");
    EXPECT_NE(e.where().find(where), std::string::npos) << "where: " << e.where() << " (" << e.what() << ")";
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("nyh_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Nyh, PyramidLayout) {
  auto L = pyramid_layout(9, 5);  // 8 x 4 cells
  ASSERT_EQ(L.size(), 3u);
  EXPECT_EQ(L[0].nx, 4u);
  EXPECT_EQ(L[0].ny, 2u);
  EXPECT_EQ(L[1].nx, 2u);
  EXPECT_EQ(L[1].ny, 1u);
  EXPECT_EQ(L[2].nx, 1u);
  EXPECT_EQ(L[2].offset, 10u);
  EXPECT_EQ(pyramid_node_count(9, 5), 11u);
  EXPECT_EQ(pyramid_layout(2, 2).size(), 1u);
  // Memory promise: the pyramid costs at most 8/3 bytes per sample on large grids.
  EXPECT_LT(double(pyramid_node_count(8193, 8193)) * 8 / (8193.0 * 8193.0), 2.67);
}

TEST(Nyh, RoundTrip) {
  HeightmapData d = sample_data();
  fs::path p = temp_dir() / "dem.nyh";
  write_heightmap(p.string(), d);
  HeightmapFile f = HeightmapFile::open(p.string());
  EXPECT_EQ(f.version(), kFormatVersion);
  ASSERT_EQ(f.width(), 7u);
  ASSERT_EQ(f.height(), 5u);
  EXPECT_EQ(f.valid_count(), 33u);
  EXPECT_EQ(f.tile_level(), 2u);
  EXPECT_TRUE(f.is_nodata(0));
  EXPECT_TRUE(f.is_nodata(2 * 7 + 3));
  EXPECT_FALSE(f.is_nodata(1));
  float lo = 1e30f, hi = -1e30f;
  for (uint64_t i = 0; i < 35; ++i) {
    EXPECT_TRUE(std::isfinite(f.heights()[i]));
    if (!f.is_nodata(i)) {
      EXPECT_EQ(f.heights()[i], d.heights[i]);
      lo = std::min(lo, d.heights[i]);
      hi = std::max(hi, d.heights[i]);
    }
  }
  EXPECT_EQ(f.height_min(), lo);
  EXPECT_EQ(f.height_max(), hi);
  // Level-1 node (0, 0) covers samples [0, 2] x [0, 2] except sample 0 (no-data).
  float n_lo = 1e30f, n_hi = -1e30f;
  for (int y = 0; y <= 2; ++y)
    for (int x = 0; x <= 2; ++x)
      if (x + y > 0) {
        n_lo = std::min(n_lo, d.heights[y * 7 + x]);
        n_hi = std::max(n_hi, d.heights[y * 7 + x]);
      }
  EXPECT_EQ(f.pyramid()[0], n_lo);
  EXPECT_EQ(f.pyramid()[1], n_hi);
  const Georeference& g = f.georeference();
  EXPECT_EQ(g.spacing_x_m, 27.5);
  EXPECT_EQ(g.spacing_y_m, 30.9);
  EXPECT_EQ(g.exaggeration, 2);
  EXPECT_EQ(g.origin_x, 7.25);
  EXPECT_EQ(g.step_y, 1.0 / 3600);
  EXPECT_TRUE(g.geographic);
  EXPECT_TRUE(g.pixel_is_point);
  EXPECT_EQ(g.crs_wkt, d.geo.crs_wkt);
  EXPECT_EQ(f.source_path(), d.source_path);
  EXPECT_EQ(f.source_hash(), d.source_hash);
  EXPECT_EQ(f.settings_json(), d.settings_json);
  EXPECT_EQ(f.tool_version(), version_string());
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.heights()) % 64, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.pyramid()) % 64, 0u);
  EXPECT_EQ(f.file_size(), fs::file_size(p));
  HeightmapFile g2 = std::move(f);
  EXPECT_EQ(g2.heights()[1], d.heights[1]);
  // Same bytes through encode, deterministic.
  std::vector<uint8_t> a = encode_heightmap(d), b = encode_heightmap(d);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), fs::file_size(p));
  fs::remove_all(p.parent_path());
}

TEST(Nyh, RoundTripWithoutNodataAndLargerGrid) {
  HeightmapData d = sample_data(130, 67, false);
  d.tile_level = 6;
  d.settings_json.clear();
  std::vector<uint8_t> bytes = encode_heightmap(d);
  HeightmapFile f = HeightmapFile::from_memory(bytes.data(), bytes.size());
  EXPECT_EQ(f.nodata_mask(), nullptr);
  EXPECT_EQ(f.valid_count(), 130u * 67u);
  EXPECT_EQ(f.settings_json(), "{}");
  EXPECT_EQ(f.levels().size(), 8u);  // 129 cells -> 65, 33, 17, 9, 5, 3, 2, 1
}

TEST(Nyh, WriterRefusesBadDataAndWritesNothing) {
  fs::path p = temp_dir() / "bad.nyh";
  HeightmapData d = sample_data();
  d.heights[1] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(write_heightmap(p.string(), d), RuntimeError);
  EXPECT_FALSE(fs::exists(p));
  d = sample_data();
  std::fill(d.nodata.begin(), d.nodata.end(), 0xff);
  EXPECT_THROW(encode_heightmap(d), RuntimeError);
  d = sample_data();
  d.geo.spacing_x_m = 0;
  EXPECT_THROW(write_heightmap(p.string(), d), RuntimeError);
  d = sample_data();
  d.geo.step_y = -1;
  EXPECT_THROW(encode_heightmap(d), RuntimeError);
  d = sample_data();
  d.width = 1;
  d.heights.resize(5);
  d.nodata.clear();
  EXPECT_THROW(encode_heightmap(d), RuntimeError);
  d = sample_data();
  d.source_hash = "xyz";
  EXPECT_THROW(encode_heightmap(d), RuntimeError);
  EXPECT_FALSE(fs::exists(p));
  for (const auto& e : fs::directory_iterator(p.parent_path())) ADD_FAILURE() << "left behind: " << e.path();
  fs::remove_all(p.parent_path());
}

TEST(Nyh, CorruptionsAreNamedWithTheirByte) {
  const std::vector<uint8_t> good = encode_heightmap(sample_data());
  std::vector<uint8_t> b;
  b = good;
  b[1] = 'X';
  expect_refused(b, "byte 1", "bad magic");
  b = good;
  poke<uint32_t>(b, 8, 2);
  expect_refused(b, "byte 8", "unsupported version 2");
  b = good;
  b.resize(b.size() - 3);
  expect_refused(b, "byte 16", "truncated");
  expect_refused(std::vector<uint8_t>(good.begin(), good.begin() + 30), "byte 30", "header");
  b = good;
  poke<uint32_t>(b, 24, 1);
  expect_refused(b, "byte 24", "width 1");
  b = good;
  poke<uint32_t>(b, 28, 2000000);
  expect_refused(b, "byte 28", "height 2000000");
  b = good;
  poke<uint32_t>(b, 48, 0);
  expect_refused(b, "byte 48", "tile level");
  b = good;
  poke<uint32_t>(b, 52, 0x80);
  expect_refused(b, "byte 52", "unknown flag");
  b = good;
  b[60] = 1;
  expect_refused(b, "byte 60", "reserved");
  b = good;
  poke<uint32_t>(b, 32, 1u << 30);
  expect_refused(b, "byte 32", "do not fit");

  Located heights = locate(good, "heights");
  b = good;
  poke<float>(b, heights.offset + 4 * 3, std::numeric_limits<float>::quiet_NaN());
  expect_refused(b, "byte " + std::to_string(heights.offset + 12) + " (section heights)",
                 "NaN height at sample (3, 0)");
  b = good;
  poke<float>(b, heights.offset, std::numeric_limits<float>::infinity());  // a no-data sample
  expect_refused(b, "(section heights)", "must still hold a finite value");
  b = good;
  poke<float>(b, heights.offset + 4 * 8, 1e6f);  // pyramid no longer matches
  expect_refused(b, "(section pyramid)", "level 1 node (0, 0)");
  b = good;
  poke<uint64_t>(b, heights.entry + 16, heights.offset + 4);
  expect_refused(b, "byte " + std::to_string(heights.entry + 16), "not 64-byte aligned");
  b = good;
  poke<uint64_t>(b, heights.entry + 24, 1ull << 62);
  expect_refused(b, "(section heights)", "runs past the end");
  b = good;
  poke<uint32_t>(b, heights.entry + 4, 2);
  expect_refused(b, "(section heights)", "element type 2");

  Located pyr = locate(good, "pyramid");
  b = good;
  poke<uint64_t>(b, pyr.entry + 16, heights.offset);
  expect_refused(b, "", "overlaps");
  b = good;
  poke<float>(b, pyr.offset + 4, 1e9f);
  expect_refused(b, "(section pyramid)", "holds [");

  Located mask = locate(good, "nodata");
  b = good;
  b[mask.offset + 4] = 0x80;  // bit 39: past the 35 samples
  expect_refused(b, "(section nodata)", "bits past the last sample");
  b = good;
  poke<uint32_t>(b, 52, 0x5);  // flag off, section present
  expect_refused(b, "byte 52", "no-data flag");
  b = good;
  for (int i = 0; i < 5; ++i) b[mask.offset + i] = i == 4 ? 0x07 : 0xff;
  expect_refused(b, "(section nodata)", "every sample is no-data");

  Located geo = locate(good, "georeference");
  b = good;
  poke<double>(b, geo.offset, -2.0);
  expect_refused(b, "byte " + std::to_string(geo.offset) + " (section georeference)", "spacing_x_m -2 is not positive");
  b = good;
  poke<double>(b, geo.offset + 16, 0.0);
  expect_refused(b, "(section georeference)", "exaggeration 0");
  b = good;
  poke<double>(b, geo.offset + 24, std::numeric_limits<double>::infinity());
  expect_refused(b, "(section georeference)", "not finite");
  b = good;
  poke<double>(b, geo.offset + 48, 0.0);
  expect_refused(b, "(section georeference)", "step_y");
  b = good;
  poke<double>(b, geo.offset + 56, -1e3);
  expect_refused(b, "(section georeference)", "height range");

  Located crs = locate(good, "crs");
  b = good;
  poke<uint32_t>(b, crs.offset, 1000);
  expect_refused(b, "(section crs)", "runs past the end of the section");
  b = good;
  b[crs.offset + 5] = 0xff;
  expect_refused(b, "(section crs)", "UTF-8");
  Located prov = locate(good, "provenance");
  b = good;
  poke<uint32_t>(b, prov.entry + 12, 3);
  expect_refused(b, "(section provenance)", "count 3, expected 4");
}

TEST(Nyh, MissingFileDirectoryAndRandomMutationsNeverCrash) {
  EXPECT_THROW(HeightmapFile::open("/nonexistent/x.nyh"), InputError);
  EXPECT_THROW(HeightmapFile::open("/"), InputError);
  const std::vector<uint8_t> good = encode_heightmap(sample_data());
  for (size_t n = 0; n < good.size(); n += 7) {
    std::vector<uint8_t> b(good.begin(), good.begin() + n);
    EXPECT_THROW(HeightmapFile::from_memory(b.data(), b.size()), InputError) << n;
  }
  std::mt19937 rng(5);
  int accepted = 0;
  for (int k = 0; k < 4000; ++k) {
    std::vector<uint8_t> b = good;
    int flips = 1 + int(rng() % 4);
    for (int f = 0; f < flips; ++f) {
      size_t at = rng() % b.size();
      if (rng() % 2)
        b[at] ^= uint8_t(1u << (rng() % 8));
      else
        b[at] = uint8_t(rng());
    }
    try {
      HeightmapFile f = HeightmapFile::from_memory(b.data(), b.size());
      for (uint64_t i = 0; i < f.sample_count(); ++i) ASSERT_TRUE(std::isfinite(f.heights()[i]));
      ++accepted;  // a flip in padding or a string body may be harmless
    } catch (const InputError&) {
    }
  }
  EXPECT_LT(accepted, 4000);
}

// Issue 16, class 1: values that do not survive float32 or the intersector's arithmetic are refused
// by the writer (RuntimeError: a builder bug) and by the reader (InputError naming the byte).
TEST(Nyh, GeoreferenceLimitsOfFloat32) {
  EXPECT_EQ(georeference_problem(sample_data().geo, -5, 5, 7, 5), "");
  auto with = [](auto change) {
    HeightmapData d = sample_data();
    change(d);
    return d;
  };
  const std::vector<HeightmapData> bad = {
      with([](HeightmapData& d) { d.geo.spacing_x_m = 5e-324; }),
      with([](HeightmapData& d) { d.geo.spacing_y_m = 1e10; }),
      with([](HeightmapData& d) { d.geo.exaggeration = 1e-50; }),
      with([](HeightmapData& d) { d.geo.exaggeration = 1e38; }),
      with([](HeightmapData& d) { d.heights[5] = 3e38f; }),
      with([](HeightmapData& d) { d.heights[5] = -2e9f; }),
  };
  for (const HeightmapData& d : bad) {
    EXPECT_THROW(encode_heightmap(d), RuntimeError);
  }
  std::string e;
  try {
    encode_heightmap(bad[2]);
  } catch (const RuntimeError& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("exaggeration 1e-50 is outside [1e-06, 1e+06]"), std::string::npos) << e;
  // A hand-edited file: spacing_x_m 5e-324 at the start of the georeference section.
  const std::vector<uint8_t> good = encode_heightmap(sample_data());
  Located g = locate(good, "georeference");
  std::vector<uint8_t> b = good;
  poke<double>(b, g.offset, 5e-324);
  expect_refused(b, "byte " + std::to_string(g.offset) + " (section georeference)", "spacing_x_m");
  b = good;
  poke<double>(b, g.offset + 16, 1e38);
  expect_refused(b, "(section georeference)", "exaggeration");
}

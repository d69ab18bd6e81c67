#include "film/film.h"

#include <ImfChannelList.h>
#include <ImfChannelListAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <half.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "core/error.h"
#include "core/file.h"
#include "film/effect_frame.h"

namespace fs = std::filesystem;
using namespace nytr;
using namespace nytr::film;

namespace {

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("nytr_film_" + std::string(info->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, ec);
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  fs::path path_;
};

// Deterministic pseudo-random samples: a pure function of (pixel, sample index), like the sampler.
struct SampleGen {
  uint64_t state;
  SampleGen(int x, int y, int i)
      : state(uint64_t(x) * 0x9E3779B97F4A7C15ull ^ uint64_t(y) * 0xC2B2AE3D27D4EB4Full ^
              uint64_t(i) * 0x165667B19E3779F9ull) {}
  float next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return float(z >> 40) / float(1 << 24);
  }
};

const FilmLayout kLayout{37, 23, {"key", "fill"}};

SampleRecord make_sample(int x, int y, int i, Color groups[2]) {
  SampleGen g(x, y, i);
  SampleRecord s;
  s.hit = g.next() < 0.75f;
  s.alpha = s.hit ? 1.f : 0.f;
  s.emission = Color(g.next(), 0.f, g.next()) * (s.hit ? 0.5f : 2.f);
  s.direct = s.hit ? Color(g.next(), g.next(), g.next()) : Color(0.f);
  s.indirect = s.hit ? Color(g.next(), g.next(), g.next()) * 0.25f : Color(0.f);
  s.L = s.emission + s.direct + s.indirect;
  groups[0] = s.direct;
  groups[1] = s.L - s.direct;
  s.light_groups = groups;
  if (s.hit) {
    s.depth = 1.f + 10.f * g.next();
    s.P = Vec3(g.next(), g.next(), g.next()) * 4.f - 2.f;
    s.N = glm::normalize(Vec3(g.next(), g.next(), g.next()) + 0.1f);
    s.albedo = Color(g.next(), g.next(), g.next());
    // Objects in bands, with a neighbour mixed in near band edges.
    s.object_id = uint32_t((x / 6 + y / 5 + (g.next() < 0.3f ? 1 : 0)) % 5);
    s.material_id = s.object_id % 3;
  }
  return s;
}

void render(Film& film, int spp) {
  const PixelRect& r = film.rect();
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      for (int i = 0; i < spp; ++i) {
        Color groups[2];
        film.add_sample(x, y, make_sample(x, y, i, groups));
      }
}

}  // namespace

TEST(Film, MeansOfSamples) {
  Film film(FilmLayout{4, 3, {"sun"}});
  Color sun[1];
  SampleRecord a;
  a.L = Color(1.f, 2.f, 3.f);
  a.alpha = 1.f;
  a.emission = Color(0.5f);
  a.direct = Color(0.25f, 1.f, 2.f);
  a.indirect = a.L - a.emission - a.direct;
  sun[0] = a.L;
  a.light_groups = sun;
  a.hit = true;
  a.depth = 2.f;
  a.P = Vec3(1.f, 2.f, 3.f);
  a.N = Vec3(0.f, 0.f, 1.f);
  a.albedo = Color(0.8f);
  a.object_id = 7;
  a.material_id = 2;
  SampleRecord b;  // escaped: black, no hit
  film.add_sample(1, 2, a);
  film.add_sample(1, 2, b);
  film.add_sample(1, 2, a);
  film.add_sample(1, 2, b);

  EXPECT_EQ(film.sample_count(1, 2), 4u);
  EXPECT_EQ(film.hit_count(1, 2), 2u);
  EXPECT_EQ(film.beauty(1, 2), Color(0.5f, 1.f, 1.5f));
  EXPECT_EQ(film.alpha(1, 2), 0.5f);
  EXPECT_EQ(film.channel("emission", 1, 2), Color(0.25f));
  EXPECT_EQ(film.channel("direct", 1, 2), Color(0.125f, 0.5f, 1.f));
  EXPECT_EQ(film.channel("light.sun", 1, 2), film.beauty(1, 2));
  // Primary-hit data: means over the samples that hit.
  EXPECT_EQ(film.depth(1, 2), 2.f);
  EXPECT_EQ(film.channel("P", 1, 2), Vec3(1.f, 2.f, 3.f));
  EXPECT_EQ(film.channel("N", 1, 2), Vec3(0.f, 0.f, 1.f));
  EXPECT_EQ(film.channel("albedo", 1, 2), Color(0.8f));
  EXPECT_EQ(film.object_id(1, 2), 7u);  // a tie with the background goes to the object
  EXPECT_EQ(film.material_id(1, 2), 2u);
  auto cov = film.object_coverage(1, 2);
  ASSERT_EQ(cov.size(), 1u);
  EXPECT_EQ(cov[0].coverage, 0.5f);

  // An untouched pixel.
  EXPECT_EQ(film.sample_count(0, 0), 0u);
  EXPECT_EQ(film.beauty(0, 0), Color(0.f));
  EXPECT_EQ(film.depth(0, 0), kInfinity);
  EXPECT_EQ(film.object_id(0, 0), kBackgroundId);
  EXPECT_TRUE(film.object_coverage(0, 0).empty());

  EXPECT_THROW(film.channel("specular", 0, 0), UsageError);
  EXPECT_THROW(film.channel("light.moon", 0, 0), UsageError);
}

TEST(Film, InvalidLayoutsAreRejected) {
  EXPECT_THROW(Film(FilmLayout{0, 10, {}}), UsageError);
  EXPECT_THROW(Film(FilmLayout{10, 10, {"a", "a"}}), UsageError);
  EXPECT_THROW(Film(FilmLayout{10, 10, {"a.b"}}), UsageError);
  EXPECT_THROW(Film(FilmLayout{10, 10, {""}}), UsageError);
}

TEST(Film, MillionsOfSamplesStayExact) {
  // A float accumulator would drift by ~1e-3 relative here; the double sums do not.
  Film film(FilmLayout{1, 1, {}});
  SampleRecord s;
  s.L = Color(0.1f, 0.3f, 0.7f);
  s.hit = true;
  s.depth = 0.1f;
  const int n = 2'000'000;
  for (int i = 0; i < n; ++i) film.add_sample(0, 0, s);
  EXPECT_EQ(film.sample_count(0, 0), uint64_t(n));
  EXPECT_EQ(film.beauty(0, 0), s.L);
  EXPECT_EQ(film.depth(0, 0), 0.1f);
}

TEST(Film, MajorityIdAndCoverageRanks) {
  Film film(FilmLayout{1, 1, {}});
  auto add = [&](bool hit, uint32_t object, int times) {
    SampleRecord s;
    s.hit = hit;
    s.object_id = object;
    s.material_id = object;
    for (int i = 0; i < times; ++i) film.add_sample(0, 0, s);
  };
  add(true, 5, 3);
  add(true, 2, 3);
  add(true, 9, 1);
  add(false, 0, 5);  // background covers most
  EXPECT_EQ(film.object_id(0, 0), kBackgroundId);
  add(true, 9, 5);  // now 9 has 6 of 17, the background 5
  EXPECT_EQ(film.object_id(0, 0), 9u);
  add(true, 2, 3);  // 2 ties with 9: the smaller id wins
  EXPECT_EQ(film.object_id(0, 0), 2u);
  auto cov = film.object_coverage(0, 0);
  ASSERT_EQ(cov.size(), 3u);
  EXPECT_EQ(cov[0].id, 2u);
  EXPECT_EQ(cov[1].id, 9u);
  EXPECT_EQ(cov[2].id, 5u);
  EXPECT_FLOAT_EQ(cov[0].coverage, 6.f / 20.f);
  EXPECT_FLOAT_EQ(cov[2].coverage, 3.f / 20.f);
}

TEST(Film, TilesSerializeAndMergeBitForBit) {
  Film direct(kLayout);
  render(direct, 5);

  Film merged(kLayout);
  const int t = 8;  // tiles of 8x8, clipped at the right and bottom edges
  for (int y0 = 0; y0 < kLayout.height; y0 += t)
    for (int x0 = 0; x0 < kLayout.width; x0 += t) {
      Film tile = merged.tile(x0, y0, std::min(x0 + t, kLayout.width), std::min(y0 + t, kLayout.height));
      EXPECT_EQ(tile.sample_count(x0, y0), 0u);
      render(tile, 5);
      std::vector<uint8_t> bytes = tile.serialize();
      Film back = Film::deserialize(bytes.data(), bytes.size());
      EXPECT_EQ(back.rect(), tile.rect());
      EXPECT_EQ(back.serialize(), bytes);
      merged.merge_tile(back);
    }
  EXPECT_EQ(merged.serialize(), direct.serialize());
  for (int y = 0; y < kLayout.height; ++y)
    for (int x = 0; x < kLayout.width; ++x) ASSERT_EQ(merged.beauty(x, y), direct.beauty(x, y));
}

TEST(Film, MergingPassesKeepsCoverageCanonical) {
  // Two passes over the same pixels: the id lists end up in the same (sorted) order however the
  // samples arrived, so only the double sums may differ by rounding, and counts are exact.
  Film a(kLayout), b(kLayout), c(kLayout);
  render(a, 3);
  Film second(kLayout);
  for (int y = 0; y < kLayout.height; ++y)
    for (int x = 0; x < kLayout.width; ++x)
      for (int i = 3; i < 6; ++i) {
        Color g[2];
        second.add_sample(x, y, make_sample(x, y, i, g));
      }
  b.merge_tile(a);
  b.merge_tile(second);
  render(c, 6);
  for (int y = 0; y < kLayout.height; ++y)
    for (int x = 0; x < kLayout.width; ++x) {
      ASSERT_EQ(b.sample_count(x, y), c.sample_count(x, y));
      ASSERT_EQ(b.object_id(x, y), c.object_id(x, y));
      auto cb = b.object_coverage(x, y), cc = c.object_coverage(x, y);
      ASSERT_EQ(cb.size(), cc.size());
      for (size_t k = 0; k < cb.size(); ++k) ASSERT_EQ(cb[k].id, cc[k].id);
    }
}

TEST(Film, ConcurrentRowsAreDeterministic) {
  Film serial(kLayout), parallel(kLayout);
  render(serial, 4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t)
    threads.emplace_back([&, t] {
      for (int y = t; y < kLayout.height; y += 3)
        for (int x = 0; x < kLayout.width; ++x)
          for (int i = 0; i < 4; ++i) {
            Color g[2];
            parallel.add_sample(x, y, make_sample(x, y, i, g));
          }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(parallel.serialize(), serial.serialize());
}

TEST(Film, DeserializeRejectsBadBytes) {
  Film film(kLayout);
  render(film, 2);
  std::vector<uint8_t> good = film.serialize();
  auto rejects = [](const std::vector<uint8_t>& bytes) {
    EXPECT_THROW(Film::deserialize(bytes.data(), bytes.size()), InputError);
  };
  rejects({});
  rejects({1, 2, 3});
  std::vector<uint8_t> garbage(4096);
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = uint8_t(i * 131 + 7);
  rejects(garbage);
  rejects(std::vector<uint8_t>(good.begin(), good.end() - 1));  // truncated
  std::vector<uint8_t> flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;  // checksum catches a flipped bit
  rejects(flipped);

  // Structurally bad data with a valid checksum: the validation behind the checksum.
  auto resealed = [](std::vector<uint8_t> b) {
    uint64_t h = hash_bytes(b.data(), b.size() - 8);
    std::memcpy(b.data() + b.size() - 8, &h, 8);
    return b;
  };
  std::vector<uint8_t> version = good;
  version[8] = 99;
  rejects(resealed(version));
  std::vector<uint8_t> rect = good;
  int32_t bad_x1 = 1000;
  std::memcpy(rect.data() + 12 + 4 * 4, &bad_x1, 4);
  rejects(resealed(rect));
  std::vector<uint8_t> extra = good;
  extra.insert(extra.end() - 8, {0, 0, 0, 0});
  rejects(resealed(extra));
  try {
    Film::deserialize(flipped.data(), flipped.size());
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "film data");
    EXPECT_TRUE(e.where().starts_with("byte ")) << e.where();
  }
}

TEST(Film, MergeRejectsForeignTiles) {
  Film film(kLayout);
  Film other(FilmLayout{37, 23, {"key"}});
  EXPECT_THROW(film.merge_tile(other.tile(0, 0, 4, 4)), RuntimeError);
  Film small(FilmLayout{37, 23, {"key", "fill"}});
  Film part = small.tile(0, 0, 10, 10);
  Film outside = small.tile(8, 8, 12, 12);
  EXPECT_THROW(part.merge_tile(outside), RuntimeError);
}

TEST(Film, ExrRoundTripOfEveryChannel) {
  TempDir dir;
  Film film(kLayout);
  render(film, 6);
  const std::vector<std::string> objects = {"floor", "teapot", "lamp", "wall", "floor"};  // "floor" twice
  const std::vector<std::string> materials = {"wood", "porcelain"};                       // material 2 has no name
  std::string path = dir.file("frame.exr");
  film.write_exr(path, objects, materials,
                 {{"nytr/spp", 6}, {"nytr/scene", std::string("cornell.json")}, {"nytr/time", 12.5}});
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"frame.exr"});  // no temporary left

  ExrImage img = read_exr(path);
  ASSERT_EQ(img.width, kLayout.width);
  ASSERT_EQ(img.height, kLayout.height);
  std::set<std::string> expected = {"R",   "G",   "B",   "A",        "depth.Z",  "P.X",      "P.Y",       "P.Z",
                                    "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B", "IndexOB.X", "IndexMA.X"};
  for (std::string l : {"direct", "indirect", "emission", "light.key", "light.fill"})
    for (std::string c : {".R", ".G", ".B"}) expected.insert(l + c);
  for (std::string l : {"CryptoObject", "CryptoMaterial"})
    for (std::string n : {"00", "01", "02"})
      for (std::string c : {".R", ".G", ".B", ".A"}) expected.insert(l + n + c);
  std::set<std::string> got;
  for (const auto& [name, v] : img.channels) got.insert(name);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(img.uint_channels.size(), 2u);

  auto at = [&](const std::string& ch, int x, int y) { return img.channels.at(ch)[size_t(y) * img.width + x]; };
  auto rgb = [&](const std::string& layer, const char* a, const char* b, const char* c, int x, int y) {
    return Vec3(at(layer + a, x, y), at(layer + b, x, y), at(layer + c, x, y));
  };
  int no_hit = 0;
  for (int y = 0; y < kLayout.height; ++y)
    for (int x = 0; x < kLayout.width; ++x) {
      ASSERT_EQ(Vec3(at("R", x, y), at("G", x, y), at("B", x, y)), film.beauty(x, y));
      ASSERT_EQ(at("A", x, y), film.alpha(x, y));
      ASSERT_EQ(at("depth.Z", x, y), film.depth(x, y));
      ASSERT_EQ(rgb("P", ".X", ".Y", ".Z", x, y), film.channel("P", x, y));
      ASSERT_EQ(rgb("N", ".X", ".Y", ".Z", x, y), film.channel("N", x, y));
      for (std::string l : {"albedo", "direct", "indirect", "emission", "light.key", "light.fill"})
        ASSERT_EQ(rgb(l, ".R", ".G", ".B", x, y), film.channel(l, x, y)) << l;
      size_t i = size_t(y) * img.width + x;
      ASSERT_EQ(img.uint_channels.at("IndexOB.X")[i], film.object_id(x, y));
      ASSERT_EQ(img.uint_channels.at("IndexMA.X")[i], film.material_id(x, y));
      ASSERT_EQ(img.channels.at("IndexOB.X")[i], float(film.object_id(x, y)));
      if (film.hit_count(x, y) == 0) {
        ++no_hit;
        EXPECT_EQ(at("depth.Z", x, y), kInfinity);
        EXPECT_EQ(img.uint_channels.at("IndexOB.X")[i], kBackgroundId);
        EXPECT_EQ(rgb("P", ".X", ".Y", ".Z", x, y), Vec3(0.f));
      }
      // Sum channels: direct + indirect + emission == beauty, light groups sum to the beauty.
      Vec3 sum = rgb("direct", ".R", ".G", ".B", x, y) + rgb("indirect", ".R", ".G", ".B", x, y) +
                 rgb("emission", ".R", ".G", ".B", x, y);
      Vec3 groups = rgb("light.key", ".R", ".G", ".B", x, y) + rgb("light.fill", ".R", ".G", ".B", x, y);
      for (int k = 0; k < 3; ++k) {
        ASSERT_NEAR(sum[k], film.beauty(x, y)[k], 1e-5f);
        ASSERT_NEAR(groups[k], film.beauty(x, y)[k], 1e-5f);
      }
    }
  (void)no_hit;

  EXPECT_EQ(img.attributes.at("nytr/spp"), "6");
  EXPECT_EQ(img.attributes.at("nytr/scene"), "cornell.json");
  EXPECT_EQ(std::stod(img.attributes.at("nytr/time")), 12.5);
  EXPECT_EQ(nlohmann::json::parse(img.attributes.at("nytr/object_names")), nlohmann::json(objects));
  EXPECT_EQ(nlohmann::json::parse(img.attributes.at("nytr/material_names")), nlohmann::json(materials));
  EXPECT_EQ(img.attributes.at("compression"), "zip");
}

TEST(Film, ExrOfATileUsesItsDataWindow) {
  TempDir dir;
  Film film(kLayout);
  Film tile = film.tile(10, 4, 20, 9);
  render(tile, 2);
  tile.write_exr(dir.file("tile.exr"), {}, {}, {});
  ExrImage img = read_exr(dir.file("tile.exr"));
  EXPECT_EQ(img.width, 10);
  EXPECT_EQ(img.height, 5);
  EXPECT_EQ(img.attributes.at("dataWindow"), "10 4 19 8");
  EXPECT_EQ(img.attributes.at("displayWindow"), "0 0 36 22");
  EXPECT_EQ(img.channels.at("R")[0], tile.beauty(10, 4).r);
}

TEST(Film, ExrAttributeNamesAreChecked) {
  TempDir dir;
  Film film(FilmLayout{2, 2, {}});
  EXPECT_THROW(film.write_exr(dir.file("a.exr"), {}, {}, {{"compression", 1}}), UsageError);
  EXPECT_THROW(film.write_exr(dir.file("a.exr"), {}, {}, {{"nytr/object_names", 1}}), UsageError);
  EXPECT_THROW(film.write_exr(dir.file("a.exr"), {}, {}, {{"x", 1}, {"x", 2}}), UsageError);
  EXPECT_TRUE(dir.entries().empty());
}

// Reference values published with the Cryptomatte specification and its Nuke implementation's tests
// (Psyop/Cryptomatte: specification/cryptomatte_specification.rtf, nuke/cryptomatte_utilities_tests.py).
TEST(Cryptomatte, HashesMatchPublishedReferences) {
  // MurmurHash3_x86_32 test vectors.
  EXPECT_EQ(cryptomatte_hash(""), 0u);
  EXPECT_EQ(cryptomatte_hash("hello"), 0x248bfa47u);
  // The specification's example manifest: name -> hex of the id float.
  EXPECT_EQ(cryptomatte_manifest_hex(cryptomatte_hash("bunny")), "13851a76");
  EXPECT_EQ(cryptomatte_manifest_hex(cryptomatte_hash("default")), "42c9679f");
  EXPECT_EQ(cryptomatte_manifest_hex(cryptomatte_hash("bunny_porcelain_mat")), "b24b26d4");
  // mm3hash_float values of the reference tests (single precision).
  const std::pair<const char*, double> floats[] = {
      {"hello", 6.0705627102400005616e-17},
      {"cube", -4.08461912519e+15},
      {"sphere", 2.79018604383e+15},
      {"plane", 3.66557617593e-11},
      {"\xd1\x80\xd0\xb0\xd0\xb2\xd0\xbd\xd0\xb8\xd0\xbd\xd0\xb0", -1.3192631212399999468e-25},
      {"m\xc3\xa4"
       "dchen",
       6.2361298211599995797e+25},
  };
  for (const auto& [name, value] : floats)
    EXPECT_EQ(cryptomatte_id_float(cryptomatte_hash(name)), float(value)) << name;
}

TEST(Cryptomatte, FloatConversionAvoidsSpecialExponents) {
  for (uint32_t h : {0u, 1u, 0x007fffffu, 0x80000000u, 0x807fffffu, 0x7f800000u, 0x7fffffffu, 0xffffffffu}) {
    float f = cryptomatte_id_float(h);
    EXPECT_TRUE(std::isnormal(f)) << std::hex << h;
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    EXPECT_EQ(bits & 0x807fffffu, h & 0x807fffffu) << "sign and mantissa are kept";
  }
  EXPECT_EQ(cryptomatte_id_float(0x3f800000u), 1.f);  // an ordinary exponent is a plain bit copy
  EXPECT_EQ(cryptomatte_layer_key("CryptoObject").size(), 7u);
}

TEST(Cryptomatte, LayersManifestAndRanks) {
  TempDir dir;
  const std::vector<std::string> objects = {"floor", "teapot", "lamp", "wall", "floor"};  // 0 and 4 share a name
  const std::vector<std::string> materials = {"wood", "porcelain"};
  Film film(kLayout);
  render(film, 16);
  std::string path = dir.file("crypto.exr");
  film.write_exr(path, objects, materials, {});
  ExrImage img = read_exr(path);

  for (const auto& [layer, names] :
       {std::pair{std::string("CryptoObject"), objects}, std::pair{std::string("CryptoMaterial"), materials}}) {
    char key[9];
    std::snprintf(key, sizeof key, "%08x", cryptomatte_hash(layer));
    std::string prefix = "cryptomatte/" + std::string(key, 7) + "/";
    ASSERT_TRUE(img.attributes.count(prefix + "name")) << prefix;
    EXPECT_EQ(img.attributes.at(prefix + "name"), layer);
    EXPECT_EQ(img.attributes.at(prefix + "hash"), "MurmurHash3_32");
    EXPECT_EQ(img.attributes.at(prefix + "conversion"), "uint32_to_float32");
    nlohmann::json manifest = nlohmann::json::parse(img.attributes.at(prefix + "manifest"));
    ASSERT_TRUE(manifest.is_object());
    for (const auto& n : names) {
      ASSERT_TRUE(manifest.contains(n)) << n;
      std::string hex = manifest[n];
      EXPECT_EQ(hex.size(), 8u);
      EXPECT_EQ(hex, cryptomatte_manifest_hex(cryptomatte_hash(n)));
    }
    if (layer == "CryptoMaterial") {  // material 2 is used but has no name
      EXPECT_EQ(manifest.value("material2", ""), cryptomatte_manifest_hex(cryptomatte_hash("material2")));
    }
  }

  auto ch = [&](const std::string& name, size_t i) { return img.channels.at(name)[i]; };
  const char* rank_channels[6][2] = {{"00.R", "00.G"}, {"00.B", "00.A"}, {"01.R", "01.G"},
                                     {"01.B", "01.A"}, {"02.R", "02.G"}, {"02.B", "02.A"}};
  int multi = 0;
  for (int y = 0; y < kLayout.height; ++y)
    for (int x = 0; x < kLayout.width; ++x) {
      size_t i = size_t(y) * kLayout.width + x;
      // Expected: coverage per *name* (ids 0 and 4 are both "floor"), from the film's counts.
      std::map<uint32_t, float> by_hash;
      for (const auto& c : film.object_coverage(x, y)) by_hash[cryptomatte_hash(objects[c.id])] += c.coverage;
      float previous = 2.f, total = 0.f;
      size_t ranks = 0;
      for (int r = 0; r < 6; ++r) {
        float id = ch(std::string("CryptoObject") + rank_channels[r][0], i);
        float cov = ch(std::string("CryptoObject") + rank_channels[r][1], i);
        EXPECT_LE(cov, previous) << "ranks sorted by coverage";
        previous = cov;
        total += cov;
        if (cov == 0.f) {
          EXPECT_EQ(id, 0.f);
          continue;
        }
        ++ranks;
        bool found = false;
        for (const auto& [h, c] : by_hash)
          if (cryptomatte_id_float(h) == id) {
            found = true;
            EXPECT_NEAR(cov, c, 1e-6f);
          }
        EXPECT_TRUE(found) << "rank " << r << " id " << id;
      }
      EXPECT_EQ(ranks, by_hash.size());
      multi += ranks > 1;
      float hit_fraction = float(film.hit_count(x, y)) / float(film.sample_count(x, y));
      EXPECT_NEAR(total, hit_fraction, 1e-6f) << "coverage sums to the hit fraction";
    }
  EXPECT_GT(multi, 50) << "the test scene should have pixels with several objects";
}

TEST(Film, PngIsSrgbEncoded) {
  TempDir dir;
  Film film(FilmLayout{5, 1, {}});
  const float values[5] = {0.f, 0.5f, 1.f, 4.f, -1.f};
  for (int x = 0; x < 5; ++x) {
    SampleRecord s;
    s.L = Color(values[x], 0.0031308f * 0.5f, 0.18f);
    s.alpha = 0.25f;
    film.add_sample(x, 0, s);
  }
  std::string path = dir.file("preview.png");
  film.write_png(path);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"preview.png"});
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  ASSERT_EQ(spec.width, 5);
  ASSERT_EQ(spec.nchannels, 3);
  std::vector<uint8_t> px(15);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
  const uint8_t expected_r[5] = {0, 188, 255, 255, 0};
  for (int x = 0; x < 5; ++x) EXPECT_EQ(px[3 * x], expected_r[x]) << x;
  EXPECT_EQ(px[1], 5);    // linear segment: 12.92 * 0.0015654 * 255 = 5.16
  EXPECT_EQ(px[2], 118);  // 0.18 linear (middle grey) -> 0.4614 sRGB
}

TEST(Film, PreviewExposureAndFilmicView) {
  const PreviewSettings standard{}, brighter{1.f, ViewTransform::standard}, filmic{0.f, ViewTransform::filmic};
  // The default is the identity (the plain clamp happens in srgb8).
  EXPECT_EQ(preview_transform(Color(0.3f, 2.f, 0.f), standard), Color(0.3f, 2.f, 0.f));
  EXPECT_FLOAT_EQ(preview_transform(Color(0.3f), brighter).r, 0.6f);
  EXPECT_FLOAT_EQ(preview_transform(Color(0.3f), {-2.f, ViewTransform::standard}).r, 0.075f);
  // Filmic: black stays black, middle grey keeps about its code, the curve rises monotonically and
  // highlights several stops above 1 are still distinct codes below 255.
  EXPECT_EQ(srgb8(preview_transform(Color(0.f), filmic).r), 0);
  EXPECT_NEAR(int(srgb8(preview_transform(Color(0.18f), filmic).r)), 118, 6);
  int last = -1;
  for (float v = 1e-4f; v < 64.f; v *= 1.25f) {
    const int code = srgb8(preview_transform(Color(v), filmic).r);
    EXPECT_GE(code, last) << v;
    last = code;
  }
  const int c1 = srgb8(preview_transform(Color(1.f), filmic).r), c4 = srgb8(preview_transform(Color(4.f), filmic).r),
            c8 = srgb8(preview_transform(Color(8.f), filmic).r);
  EXPECT_LT(c1, c4);
  EXPECT_LT(c4, c8);
  EXPECT_LT(c8, 255);
  // A saturated highlight goes towards white: its weakest channel rises.
  const Color hot = preview_transform(Color(16.f, 0.5f, 0.5f), filmic);
  EXPECT_GT(srgb8(hot.g), srgb8(preview_transform(Color(0.5f), filmic).g));
  EXPECT_THROW(parse_view_transform("agx"), UsageError);
  EXPECT_EQ(parse_view_transform("filmic"), ViewTransform::filmic);
}

TEST(Film, PngAndExrRecordThePreviewSettings) {
  TempDir dir;
  Film film(FilmLayout{2, 1, {}});
  SampleRecord s;
  s.L = Color(0.5f);
  film.add_sample(0, 0, s);
  s.L = Color(4.f);
  film.add_sample(1, 0, s);
  set_preview_settings({1.f, ViewTransform::filmic});
  const std::string png = dir.file("p.png"), exr = dir.file("p.exr");
  film.write_png(png);
  film.write_exr(exr, {}, {}, {});
  set_preview_settings({});
  EXPECT_EQ(read_exr(exr).attributes.at("nytr/preview"), "filmic, exposure 1 EV");
  auto in = OIIO::ImageInput::open(png);
  ASSERT_TRUE(in);
  std::vector<uint8_t> px(6);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
  EXPECT_EQ(px[0], srgb8(preview_transform(Color(0.5f), {1.f, ViewTransform::filmic}).r));
  EXPECT_LT(px[3], 255);  // 4 at +1 EV: not clipped
  film.write_exr(exr, {}, {}, {});
  EXPECT_EQ(read_exr(exr).attributes.at("nytr/preview"), "standard, exposure 0 EV");
}

TEST(Film, FailedWritesLeaveNoFile) {
  TempDir dir;
  Film film(FilmLayout{3, 2, {}});
  render(film, 1);
  std::string missing = dir.file("no/such/dir/frame.exr");
  EXPECT_THROW(film.write_exr(missing, {}, {}, {}), OutputError);
  EXPECT_THROW(film.write_png(dir.file("no/such/dir/frame.png")), OutputError);
  EXPECT_TRUE(dir.entries().empty());

  // An unwritable directory. Root ignores permission bits, so as root use /proc, where creating a
  // file fails however the permissions read.
  fs::path locked = dir.path() / "locked";
  fs::create_directory(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  std::string target = geteuid() == 0 ? "/proc/nytr_film_test.exr" : (locked / "frame.exr").string();
  EXPECT_THROW(film.write_exr(target, {}, {}, {}), OutputError);
  EXPECT_FALSE(fs::exists(target));
  std::string png_target = geteuid() == 0 ? "/proc/nytr_film_test.png" : (locked / "frame.png").string();
  EXPECT_THROW(film.write_png(png_target), OutputError);
  EXPECT_FALSE(fs::exists(png_target));
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(locked));
}

TEST(Film, ReadExrNamesTheFile) {
  TempDir dir;
  try {
    read_exr(dir.file("missing.exr"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir.file("missing.exr"));
  }
  std::string junk = dir.file("junk.exr");
  FILE* f = std::fopen(junk.c_str(), "wb");
  std::fputs("this is not an image", f);
  std::fclose(f);
  EXPECT_THROW(read_exr(junk), InputError);
}

// The bound of the header against the file (exr_bounds.cpp) takes every compression's best case:
// constant images, which compress the most, of every compression OpenEXR writes, are read.
TEST(Film, ConstantImagesOfEveryCompressionAreRead) {
  TempDir dir;
  const int w = 512, h = 512;
  std::vector<half> pixels(size_t(w) * h, half(0.25f));
  for (int c = 0; c < int(Imf::NUM_COMPRESSION_METHODS); ++c) {
    SCOPED_TRACE(c);
    const std::string path = dir.file("constant" + std::to_string(c) + ".exr");
    {
      Imf::Header header(w, h);
      header.compression() = Imf::Compression(c);
      header.setType(Imf::SCANLINEIMAGE);
      Imf::FrameBuffer fb;
      for (const char* name : {"B", "G", "R"}) {
        header.channels().insert(name, Imf::Channel(Imf::HALF));
        fb.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(pixels.data()), sizeof(half), sizeof(half) * w));
      }
      Imf::MultiPartOutputFile file(path.c_str(), &header, 1);
      Imf::OutputPart part(file, 0);
      part.setFrameBuffer(fb);
      part.writePixels(h);
    }
    ExrImage img = read_exr(path);
    ASSERT_EQ(img.width, w);
    EXPECT_NEAR(img.channels.at("G")[size_t(w) * h - 1], 0.25f, 1e-3f);  // DWA is lossy
  }
}

// A header that claims more than the file holds is refused before OpenEXR allocates for it.
TEST(Film, HeadersBeyondTheFileAreRefused) {
  TempDir dir;
  const std::string path = dir.file("small.exr");
  {
    Imf::Header header(4, 4);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.setType(Imf::SCANLINEIMAGE);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    Imf::ChannelList aux;  // an attribute of type chlist that is not the image's channel list
    aux.insert("Z", Imf::Channel(Imf::HALF));
    header.insert("aux", Imf::ChannelListAttribute(aux));
    std::vector<float> y(16, 1.f);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(y.data()), 4, 16));
    Imf::MultiPartOutputFile file(path.c_str(), &header, 1);
    Imf::OutputPart part(file, 0);
    part.setFrameBuffer(fb);
    part.writePixels(4);
  }
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto with = [&](const std::string& name, const std::string& value) {  // the attribute's value replaced
    std::string b = bytes;
    const size_t at = b.find(name + '\0') + name.size() + 1;
    const size_t v = b.find('\0', at) + 1 + 4;
    b.replace(v, value.size(), value);
    const std::string out = dir.file("edited.exr");
    std::ofstream(out, std::ios::binary) << b;
    return out;
  };
  auto box = [](int32_t x1, int32_t y1) {
    std::string s(16, '\0');
    std::memcpy(&s[8], &x1, 4);
    std::memcpy(&s[12], &y1, 4);
    return s;
  };
  auto error = [](const std::string& file) {
    try {
      read_exr(file);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  // 4096 x 16 floats (one chunk) cannot come from the few bytes after the header, even deflated at 1032 : 1.
  std::string e = error(with("dataWindow", box(4095, 15)));
  EXPECT_NE(e.find("edited.exr: a data window of 4096x16 pixels of 4 bytes (ZIP compression) needs more than"),
            std::string::npos)
      << e;
  e = error(with("dataWindow", box(3, (1 << 30))));
  EXPECT_NE(e.find("needs 67108865 chunks"), std::string::npos) << e;
  e = error(with("compression", std::string(1, char(42))));
  EXPECT_NE(e.find("edited.exr: unknown compression 42"), std::string::npos) << e;
  // A stated size that differs from what OpenEXR reads for the type: OpenEXR would go on reading
  // inside the value as if it were the next attribute (a fuzzed 5 KB file asked it for 1.6 GB).
  auto resized = [&](const std::string& name, int32_t more) {  // the attribute's stated size changed
    std::string b = bytes;
    const size_t at = b.find(name + '\0') + name.size() + 1;
    const size_t size_at = b.find('\0', at) + 1;
    int32_t size;
    std::memcpy(&size, &b[size_at], 4);
    size += more;
    std::memcpy(&b[size_at], &size, 4);
    b.insert(size_at + 4, std::string(size_t(std::max(more, 0)), '\0'));  // the file keeps its layout otherwise
    const std::string out = dir.file("edited.exr");
    std::ofstream(out, std::ios::binary) << b;
    return out;
  };
  e = error(resized("compression", 1));
  EXPECT_NE(e.find("edited.exr:byte "), std::string::npos) << e;
  EXPECT_NE(e.find("attribute 'compression' of type compression is 2 bytes (1 expected)"), std::string::npos) << e;
  e = error(resized("channels", 17));
  EXPECT_NE(e.find("attribute 'channels': the channel list ends before the attribute's end"), std::string::npos) << e;
  e = error(resized("channels", -1));
  EXPECT_NE(e.find("attribute 'channels': the channel list ends past the attribute's end"), std::string::npos) << e;
  // Any attribute of type chlist is read as a channel list, and a name given twice is refused.
  auto renamed = [&](const std::string& from, const std::string& to) {
    std::string b = bytes;
    b.replace(b.find(from + '\0'), from.size(), to);
    const std::string out = dir.file("edited.exr");
    std::ofstream(out, std::ios::binary) << b;
    return out;
  };
  e = error(resized("aux", 17));
  EXPECT_NE(e.find("attribute 'aux': the channel list ends before the attribute's end"), std::string::npos) << e;
  e = error(renamed("aux", "channels"));
  EXPECT_NE(e.find("attribute 'channels' is given twice"), std::string::npos) << e;
  EXPECT_EQ(error(path), "read");
}

TEST(Film, EffectChannelsAccumulateSerializeAndWrite) {
  FilmLayout layout{3, 2, {"key"}, true};
  Film film(layout);
  EffectSample fx;
  fx.direct_diffuse = Color(1.f, 2.f, 3.f);
  fx.direct_specular = Color(0.5f);
  fx.indirect_diffuse = Color(0.25f);
  fx.indirect_specular = Color(0.125f);
  fx.unshadowed = Color(4.f);
  fx.diffuse_albedo = Color(0.75f);
  SampleRecord hit;
  hit.hit = true;
  hit.fx = &fx;
  SampleRecord miss;  // escaped: no breakdown, counts as zero
  film.add_sample(2, 1, hit);
  film.add_sample(2, 1, miss);
  EXPECT_EQ(film.channel("fx.direct_diffuse", 2, 1), Color(0.5f, 1.f, 1.5f));  // mean over all samples
  EXPECT_EQ(film.channel("fx.unshadowed", 2, 1), Color(2.f));
  EXPECT_EQ(film.channel("fx.albedo", 2, 1), Color(0.75f));  // primary-hit data: mean over hits
  // Tiles carry the flag; a film without it refuses them.
  Film tile = film.tile(2, 1, 3, 2);
  tile.add_sample(2, 1, hit);
  std::vector<uint8_t> bytes = tile.serialize();
  Film back = Film::deserialize(bytes.data(), bytes.size());
  EXPECT_TRUE(back.layout().effect_channels);
  film.merge_tile(back);
  EXPECT_EQ(film.channel("fx.indirect_specular", 2, 1), Color(0.25f / 3.f));
  Film plain(FilmLayout{3, 2, {"key"}});
  EXPECT_THROW(plain.merge_tile(back), RuntimeError);
  EXPECT_THROW(plain.channel("fx.unshadowed", 0, 0), UsageError);
  std::string path = (std::filesystem::temp_directory_path() / "nytr_film_fx_test.exr").string();
  film.write_exr(path, {}, {}, {});
  ExrImage img = read_exr(path);
  EXPECT_FLOAT_EQ(img.channels.at("fx.direct_specular.G")[1 * 3 + 2], film.channel("fx.direct_specular", 2, 1).g);
  EXPECT_FLOAT_EQ(img.channels.at("fx.albedo.B")[1 * 3 + 2], 0.75f);
  EXPECT_EQ(img.channels.count("fx.unshadowed.R"), 1u);
  std::filesystem::remove(path);
}

// ---- the effect part (film/effect_frame.h) ------------------------------------------------------------

TEST(EffectFrame, HalfConversionIsExactBothWays) {
  for (uint32_t b = 0; b < 65536; ++b) {
    half h;
    h.setBits(uint16_t(b));
    float ours = half_to_float(uint16_t(b)), theirs = float(h);
    if (std::isnan(theirs)) {
      EXPECT_TRUE(std::isnan(ours)) << b;
      continue;
    }
    ASSERT_EQ(std::bit_cast<uint32_t>(ours), std::bit_cast<uint32_t>(theirs)) << b;
    ASSERT_EQ(float_to_half(ours), uint16_t(b)) << b;
  }
  EXPECT_EQ(half_to_float(float_to_half(1e6f)), std::numeric_limits<float>::infinity());  // above 65504
  EXPECT_EQ(half_to_float(float_to_half(1.f + 1.f / 4096.f)), 1.f);                       // ties to even
}

TEST(EffectFrame, LayersAreTheFilmsFxChannels) {
  // The effect part's fx order is the film's (its accumulation slots): one list of names.
  FilmLayout layout{1, 1, {}, true};
  Film film(layout);
  for (const char* name : kEffectLayers) EXPECT_NO_THROW(film.channel(name, 0, 0)) << name;
}

namespace {

// A film with the breakdown, light groups and ids, rendered with make_sample and an fx record per sample.
Film effect_film(const PixelRect& rect) {
  FilmLayout layout{kLayout.width, kLayout.height, kLayout.light_groups, true};
  Film film = Film(layout).tile(rect.x0, rect.y0, rect.x1, rect.y1);
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) {
      if (x == rect.x0 + 1 && y == rect.y0) continue;  // a pixel without samples
      for (int i = 0; i < 3; ++i) {
        Color groups[2];
        SampleRecord s = make_sample(x, y, i, groups);
        SampleGen g(y, x, i);
        EffectSample fx;
        fx.direct_diffuse = s.direct * g.next();
        fx.direct_specular = s.direct - fx.direct_diffuse;
        fx.indirect_diffuse = s.indirect * 0.5f;
        fx.indirect_specular = s.indirect * 0.5f;
        fx.unshadowed = s.direct + Color(g.next());
        fx.diffuse_albedo = Color(g.next(), g.next(), g.next());
        s.fx = &fx;
        film.add_sample(x, y, s);
      }
    }
  return film;
}

bool same_bits(const EffectFrame& a, const EffectFrame& b) {
  return a.width == b.width && a.height == b.height && a.light_groups == b.light_groups &&
         a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(EffectPixel)) == 0 &&
         a.groups == b.groups;
}

}  // namespace

TEST(EffectFrame, WrittenAsOneUncompressedPartAndReadBackBitForBit) {
  TempDir dir;
  const PixelRect rect{5, 3, 30, 20};
  Film film = effect_film(rect);
  EffectFrame mem = film.effect_frame();
  ASSERT_EQ(mem.pixels.size(), 25u * 17u);
  // Resolved as the film resolves: the first pixel's beauty, depth of the empty pixel, ids, halves.
  EXPECT_EQ(mem.rgb(0), film.beauty(5, 3));
  EXPECT_EQ(mem.pixels[1].depth, kInfinity);
  EXPECT_EQ(mem.pixels[1].object_id, kBackgroundId);
  const size_t i = 7 * 25 + 11;  // pixel (16, 10)
  EXPECT_EQ(mem.pixels[i].object_id, film.object_id(16, 10));
  EXPECT_EQ(mem.pixels[i].material_id, film.material_id(16, 10));
  EXPECT_NEAR(half_to_float(mem.pixels[i].fx[4][1]), film.channel("fx.unshadowed", 16, 10).g,
              1e-3f * film.channel("fx.unshadowed", 16, 10).g);
  EXPECT_NEAR(mem.group(i, 1).b, film.channel("light.fill", 16, 10).b, 1e-3f * film.channel("light.fill", 16, 10).b);
  EXPECT_NEAR(half_to_float(mem.pixels[i].N[2]), film.channel("N", 16, 10).b, 1e-3f);

  const std::string path = dir.file("frame.exr");
  film.write_exr(path, {"a", "b"}, {"m"}, {{"nytr/scene_json", std::string("{}")}});
  EffectFrame back = read_effect_frame(path);
  EXPECT_TRUE(back.has_breakdown);
  EXPECT_TRUE(same_bits(mem, back));
  // Read in place from a mapping of the sidecar; a write changes only this copy, never the file.
  EXPECT_TRUE(back.pixels.is_view());
  EXPECT_TRUE(back.groups.is_view());
  back.pixels[0].rgb[0] += 1.f;
  EXPECT_TRUE(same_bits(mem, read_effect_frame(path)));
  EffectFrame copy = back;
  EXPECT_FALSE(copy.pixels.is_view());
  EXPECT_EQ(copy.pixels[0].rgb[0], back.pixels[0].rgb[0]);
  EXPECT_EQ(back.attributes.at("nytr/scene_json"), "{}");
  // One part (Blender's compositor crashes on several), every channel, read by the ordinary reader
  // too; uncompressed, so that the effect channels are read by copying.
  ExrImage img = read_exr(path);
  EXPECT_EQ(img.width, 25);
  EXPECT_EQ(img.channels.count("fx.indirect_diffuse.B"), 1u);
  EXPECT_EQ(img.channels.count("CryptoObject00.R"), 1u);
  EXPECT_EQ(img.channels.at("R")[i], mem.pixels[i].rgb[0]);
  EXPECT_EQ(img.channels.at("P.Y")[i], mem.pixels[i].P[1]);
  EXPECT_EQ(img.uint_channels.at("IndexOB.X")[i], mem.pixels[i].object_id);
  EXPECT_TRUE(img.parts.empty());
  EXPECT_EQ(img.attributes.at("compression"), "none");
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  EXPECT_FALSE(in->seek_subimage(1, 0));
  // A frame without the effect channels stays ZIP-compressed.
  Film plain(kLayout);
  render(plain, 2);
  plain.write_exr(dir.file("plain.exr"), {}, {}, {});
  EXPECT_EQ(read_exr(dir.file("plain.exr")).attributes.at("compression"), "zip");
}

TEST(EffectFrame, TheSidecarHoldsTheRecordAndAStaleOneIsNotUsed) {
  TempDir dir;
  Film film = effect_film(PixelRect{5, 3, 30, 20});
  const EffectFrame mem = film.effect_frame();
  const std::string path = dir.file("frame.exr"), side = effect_sidecar_path(path);
  EXPECT_EQ(side, path + ".nyfx");
  film.write_exr(path, {"a", "b"}, {"m"}, {{"nytr/scene_json", std::string("{}")}});
  ASSERT_TRUE(std::filesystem::exists(side));
  EffectFrame back = read_effect_frame(path);
  EXPECT_TRUE(back.has_breakdown);
  EXPECT_TRUE(same_bits(mem, back));
  EXPECT_EQ(back.attributes.at("nytr/scene_json"), "{}");
  EXPECT_EQ(back.attributes.count("nytr/effect_sidecar"), 1u);
  // No temporary is left beside the two.
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"frame.exr", "frame.exr.nyfx"}));

  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto put = [](const std::string& p, const std::string& b) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << b;
  };
  // The record is read from the sidecar: a changed beauty byte in it shows in the record.
  const std::string good = bytes(side);
  // Header, names padded to 8 bytes, records.
  ASSERT_EQ(good.size(), (80 + std::string("[\"key\",\"fill\"]").size() + 7) / 8 * 8 +
                             mem.pixels.size() * sizeof(EffectPixel) + mem.groups.size() * 2);
  std::string changed = good;
  const size_t beauty0 = good.size() - mem.groups.size() * 2 - mem.pixels.size() * sizeof(EffectPixel);
  changed[beauty0 + 3] = char(changed[beauty0 + 3] ^ 0x80);  // the sign bit of pixel 0's R
  put(side, changed);
  EXPECT_EQ(std::bit_cast<uint32_t>(read_effect_frame(path).pixels[0].rgb[0]),
            std::bit_cast<uint32_t>(mem.pixels[0].rgb[0]) ^ 0x80000000u);

  // Frame re-rendered: the old sidecar (another token) is not used, the channels are read.
  std::filesystem::remove(side);
  film.write_exr(path, {"a", "b"}, {"m"}, {{"nytr/scene_json", std::string("{}")}});
  put(side, changed);
  EXPECT_TRUE(same_bits(mem, read_effect_frame(path)));
  // The frame rewritten by another program keeping the header (same token, another time).
  film.write_exr(path, {"a", "b"}, {"m"}, {{"nytr/scene_json", std::string("{}")}});
  const std::string fresh = bytes(side);
  std::string fresh_changed = fresh;
  fresh_changed[beauty0 + 3] = char(fresh_changed[beauty0 + 3] ^ 0x80);
  put(side, fresh_changed);
  EXPECT_FALSE(same_bits(mem, read_effect_frame(path)));  // still in use
  std::filesystem::last_write_time(path, std::filesystem::last_write_time(path) - std::chrono::seconds(5));
  EXPECT_TRUE(same_bits(mem, read_effect_frame(path)));
  // Truncated, not a sidecar, or missing: the channels are read, with the same bits.
  film.write_exr(path, {"a", "b"}, {"m"}, {{"nytr/scene_json", std::string("{}")}});
  const std::string current = bytes(side);
  std::string flipped = current;
  flipped[beauty0 + 3] = char(flipped[beauty0 + 3] ^ 0x80);
  put(side, flipped.substr(0, flipped.size() - 1));
  EXPECT_TRUE(same_bits(mem, read_effect_frame(path)));
  put(side, "not a sidecar");
  EXPECT_TRUE(same_bits(mem, read_effect_frame(path)));
  std::filesystem::remove(side);
  EXPECT_TRUE(same_bits(mem, read_effect_frame(path)));
}

TEST(EffectFrame, SinglePartFramesAreReadByChannelName) {
  TempDir dir;
  Film film = effect_film(PixelRect{0, 0, kLayout.width, kLayout.height});
  EffectFrame mem = film.effect_frame();
  // The same channels rewritten through OpenImageIO (ZIP, every channel float), then read as a frame.
  const std::string two = dir.file("two.exr"), one = dir.file("one.exr");
  film.write_exr(two, {}, {}, {});
  {
    auto in = OIIO::ImageInput::open(two);
    ASSERT_TRUE(in);
    OIIO::ImageSpec spec = in->spec();
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    spec.format = OIIO::TypeDesc::FLOAT;
    spec.channelformats.clear();
    auto out = OIIO::ImageOutput::create(one);
    ASSERT_TRUE(out->open(one, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
  }
  // (ids become float channels that way: the reader wants UINT ids and says which channel.)
  try {
    read_effect_frame(one);
    ADD_FAILURE() << "float ids accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("channel Index"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be UINT"), std::string::npos) << e.what();
  }
  // A plain frame (no breakdown) reads with has_breakdown false and the same other data.
  Film plain(kLayout);
  render(plain, 2);
  const std::string p = dir.file("plain.exr");
  plain.write_exr(p, {}, {}, {});
  EffectFrame f = read_effect_frame(p);
  EXPECT_FALSE(f.has_breakdown);
  EXPECT_EQ(f.light_groups, (std::vector<std::string>{"key", "fill"}));  // the film's order (nytr/light_groups)
  EXPECT_EQ(f.rgb(40), plain.beauty(40 % kLayout.width, 40 / kLayout.width));
  EXPECT_EQ(f.pixels[40].object_id, plain.object_id(40 % kLayout.width, 40 / kLayout.width));
  EXPECT_NEAR(f.group(40, 0).g, plain.channel("light.key", 40 % kLayout.width, 40 / kLayout.width).g, 2e-3f);
}

TEST(EffectFrame, BadEffectPartsNameFileAndChannel) {
  TempDir dir;
  auto write_parts = [&](const std::string& path, const std::vector<std::pair<std::string, Imf::PixelType>>& chans,
                         int effect_width) {
    Imf::Header h0(4, 3), h1(Imath::Box2i({0, 0}, {3, 2}), Imath::Box2i({0, 0}, {effect_width - 1, 2}));
    h0.setName("frame");
    h0.setType(Imf::SCANLINEIMAGE);
    h0.channels().insert("R", Imf::Channel(Imf::FLOAT));
    h1.setName(kEffectPartName);
    h1.setType(Imf::SCANLINEIMAGE);
    h1.insert("nytr/light_groups", Imf::StringAttribute("[]"));
    for (const auto& [n, t] : chans) h1.channels().insert(n, Imf::Channel(t));
    Imf::Header hs[2] = {h0, h1};
    Imf::MultiPartOutputFile file(path.c_str(), hs, 2);
    std::vector<float> zero(64 * 3, 0.f);
    for (int p = 0; p < 2; ++p) {
      Imf::OutputPart part(file, p);
      Imf::FrameBuffer fb;
      for (auto it = hs[p].channels().begin(); it != hs[p].channels().end(); ++it)
        if (it.channel().type == Imf::FLOAT || it.channel().type == Imf::UINT)
          fb.insert(it.name(), Imf::Slice(it.channel().type, reinterpret_cast<char*>(zero.data()), 4, 0));
      part.setFrameBuffer(fb);
      part.writePixels(3);
    }
  };
  auto message = [](const std::string& path) -> std::string {
    try {
      read_effect_frame(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const std::string a = dir.file("a.exr");
  write_parts(a, {{"R", Imf::FLOAT}, {"G", Imf::FLOAT}}, 4);
  std::string m = message(a);
  EXPECT_NE(m.find(a), std::string::npos) << m;
  EXPECT_NE(m.find("part nytr.effect channel B"), std::string::npos) << m;
  const std::string b = dir.file("b.exr");
  write_parts(b, {{"R", Imf::HALF}}, 4);
  EXPECT_NE(message(b).find("channel R"), std::string::npos) << message(b);
  EXPECT_NE(message(b).find("pixel type"), std::string::npos) << message(b);
  const std::string c = dir.file("c.exr");
  write_parts(c, {{"R", Imf::FLOAT}}, 5);
  EXPECT_NE(message(c).find("data window"), std::string::npos) << message(c);
  EXPECT_NE(message(dir.file("none.exr")).find("no such file"), std::string::npos);
  const std::string junk = dir.file("junk.exr");
  std::ofstream(junk) << "not an exr";
  EXPECT_NE(message(junk).find("not a readable OpenEXR"), std::string::npos) << message(junk);
}

TEST(EffectFrame, RgbaOutputsRoundTrip) {
  TempDir dir;
  const int w = 5, h = 3;
  BigVector<float> rgba(size_t(w) * h * 4);
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = float(i) * 0.01f;
  write_rgba_exr(dir.file("o.exr"), w, h, rgba, {{"nytr/renderer", std::string("x")}, {"nytr/spp", 4}});
  EXPECT_EQ(read_exr(dir.file("o.exr")).attributes.at("compression"), "none");
  ExrImage img = read_exr(dir.file("o.exr"));
  EXPECT_EQ(img.channels.size(), 4u);
  EXPECT_EQ(img.channels.at("G")[7], rgba[7 * 4 + 1]);
  EXPECT_EQ(img.channels.at("A")[14], rgba[14 * 4 + 3]);
  EXPECT_EQ(img.attributes.at("nytr/spp"), "4");
  EXPECT_THROW(write_rgba_exr(dir.file("p.exr"), w, h, rgba, {{"channels", 1}}), UsageError);
  write_rgba_png(dir.file("o.png"), w, h, rgba);
  auto in = OIIO::ImageInput::open(dir.file("o.png"));
  ASSERT_TRUE(in);
  std::vector<uint8_t> px(size_t(w) * h * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
  EXPECT_EQ(px[3 * 3 + 0], 97);  // 0.12 linear -> sRGB 0.3815 -> 97.3
  EXPECT_EQ(px[0], 0);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"o.exr", "o.png"}));
}

TEST(Film, Srgb8EqualsTheTransferCurve) {
  auto formula = [](float v) {
    v = std::isnan(v) ? 0.f : std::clamp(v, 0.f, 1.f);
    float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
    return uint8_t(std::lround(std::clamp(s, 0.f, 1.f) * 255.f));
  };
  // Every 64th float in [0, 1] (16 million of them), then the neighbours of each code's edge.
  for (uint32_t b = 0; b <= std::bit_cast<uint32_t>(1.f); b += 64) {
    float v = std::bit_cast<float>(b);
    ASSERT_EQ(srgb8(v), formula(v)) << v;
  }
  for (float v = 0.f; v <= 1.f; v += 1.f / 4096.f)
    for (float w : {std::nextafter(v, 0.f), v, std::nextafter(v, 2.f)}) ASSERT_EQ(srgb8(w), formula(w)) << w;
  EXPECT_EQ(srgb8(-1.f), 0);
  EXPECT_EQ(srgb8(std::nanf("")), 0);
  EXPECT_EQ(srgb8(7.f), 255);
  EXPECT_EQ(srgb8(std::numeric_limits<float>::infinity()), 255);
}

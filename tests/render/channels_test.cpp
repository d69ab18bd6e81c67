// The identities between nytr-render's output channels (DESIGN.md §5) on the Cornell box, built
// with the real nytr-mesh, 64x64 at 64 spp, lit by its ceiling light (group "ceiling"), a point
// light (group "fill") and a point light in no group (so the group "default"):
//   * Σ light.<g> = beauty and direct + indirect + emission = beauty, per pixel, to float rounding
//     (every sample's contributions are split exactly; sums are kept in double, written as float);
//   * emission only where the light is seen, and there exactly its radiance Ke;
//   * albedo, N, P, depth consistent with the geometry and the materials of the box;
//   * IndexOB.X indexes nytr/object_names, the Cryptomatte manifest names every object, and the
//     Cryptomatte rank-0 id is the hash of the IndexOB.X name.
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "nytr_test.h"

namespace nytr::test {
namespace {

using json = nlohmann::json;

constexpr int kW = 64, kH = 64;
constexpr double kRel = 1e-4;  // float rounding of a sum of a few float channels

const char* kScene = R"({
  "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
  "film": {"width": 64, "height": 64, "spp": 64},
  "lights": [
    {"name": "key", "type": "point", "position": [400, 450, 150], "intensity": 100000},
    {"name": "stray", "type": "point", "position": [150, 100, 300], "intensity": [20000, 10000, 5000]}
  ],
  "objects": [{"geometry": "cornell.nyg"}],
  "light_groups": {"ceiling": ["light"], "fill": ["key"]}
})";

class Channels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    build_cornell(*dir_ / "cornell.nyg");
    write_text(*dir_ / "scene.json", kScene);
    ToolRun r = render({*dir_ / "scene.json", "-o", *dir_ / "out.exr", "--seed", "5", "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_EQ(r.err, "");
    img_ = new film::ExrImage(film::read_exr(*dir_ / "out.exr"));
  }
  static void TearDownTestSuite() {
    delete img_;
    delete dir_;
  }
  void SetUp() override { ASSERT_NE(img_, nullptr); }
  const std::vector<float>& ch(const std::string& name) { return channel(*img_, name); }
  const std::vector<uint32_t>& ids() { return img_->uint_channels.at("IndexOB.X"); }
  std::vector<std::string> object_names() { return json::parse(img_->attributes.at("nytr/object_names")); }
  uint32_t id_of(const std::string& name) {
    auto n = object_names();
    auto it = std::find(n.begin(), n.end(), name);
    EXPECT_NE(it, n.end()) << name;
    return uint32_t(it - n.begin());
  }
  // Whether all of the 3x3 neighbourhood of (x, y) has id `id` (the pixel lies well inside it).
  bool interior(int x, int y, uint32_t id) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= kW || yy >= kH || ids()[size_t(yy) * kW + xx] != id) return false;
      }
    return true;
  }
  bool near_id(int x, int y, uint32_t id) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int xx = x + dx, yy = y + dy;
        if (xx >= 0 && yy >= 0 && xx < kW && yy < kH && ids()[size_t(yy) * kW + xx] == id) return true;
      }
    return false;
  }

  static ScratchDir* dir_;
  static film::ExrImage* img_;
};
ScratchDir* Channels::dir_ = nullptr;
film::ExrImage* Channels::img_ = nullptr;

void expect_close(double a, double b, const std::string& what) {
  EXPECT_LE(std::abs(a - b), kRel * std::max(std::abs(a), std::abs(b)) + 1e-7) << what << ": " << a << " vs " << b;
}

TEST_F(Channels, PreviewWritten) {
  EXPECT_TRUE(fs::exists(*dir_ / "out.png"));
  ASSERT_EQ(img_->width, kW);
  ASSERT_EQ(img_->height, kH);
}

TEST_F(Channels, LightGroupsSumToBeauty) {
  json groups = json::parse(img_->attributes.at("nytr/light_groups"));
  std::set<std::string> g(groups.begin(), groups.end());
  EXPECT_EQ(g, (std::set<std::string>{"ceiling", "fill", "default"}));
  for (const char* c : {"R", "G", "B"}) {
    const auto& beauty = ch(c);
    for (size_t i = 0; i < beauty.size(); ++i) {
      double sum = 0;
      for (const std::string& name : g) sum += ch("light." + name + "." + c)[i];
      expect_close(sum, beauty[i], std::string("Σ light groups, channel ") + c + ", pixel " + std::to_string(i));
    }
  }
  // Each group really lights the box (a group that stayed empty would pass the sum trivially).
  for (const std::string& name : g) {
    double total = 0;
    for (float v : ch("light." + name + ".R")) total += v;
    EXPECT_GT(total, 0.01 * kW * kH) << "group " << name << " is (nearly) black";
  }
}

TEST_F(Channels, DirectIndirectEmissionSumToBeauty) {
  for (const char* c : {"R", "G", "B"}) {
    const auto& beauty = ch(c);
    const auto& d = ch(std::string("direct.") + c);
    const auto& ind = ch(std::string("indirect.") + c);
    const auto& e = ch(std::string("emission.") + c);
    double total_indirect = 0;
    for (size_t i = 0; i < beauty.size(); ++i) {
      expect_close(double(d[i]) + ind[i] + e[i], beauty[i],
                   std::string("direct+indirect+emission, channel ") + c + ", pixel " + std::to_string(i));
      EXPECT_GE(d[i], 0.f);
      EXPECT_GE(ind[i], 0.f);
      total_indirect += ind[i];
    }
    EXPECT_GT(total_indirect, 0.0) << "a closed box has indirect light";
  }
}

// The coverage of object `name` in every pixel, from the Cryptomatte ranks (id, coverage) pairs.
std::vector<double> cryptomatte_coverage(const film::ExrImage& img, const std::string& name) {
  const float id = film::cryptomatte_id_float(film::cryptomatte_hash(name));
  std::vector<double> cov(size_t(img.width) * size_t(img.height), 0.0);
  for (const char* layer : {"CryptoObject00", "CryptoObject01", "CryptoObject02"})
    for (auto [idc, covc] : {std::pair{"R", "G"}, std::pair{"B", "A"}}) {
      const auto& ids = channel(img, std::string(layer) + "." + idc);
      const auto& c = channel(img, std::string(layer) + "." + covc);
      for (size_t i = 0; i < cov.size(); ++i)
        if (ids[i] == id) cov[i] += c[i];
    }
  return cov;
}

TEST_F(Channels, EmissionOnlyOnTheLight) {
  // Only the light emits, the camera sees its front, and what a camera ray sees first is counted
  // as emission: emission = Ke × (fraction of the pixel's samples hitting the light), exactly.
  const double Ke[3] = {17, 12, 4};  // cornell-box.mtl
  std::vector<double> cov = cryptomatte_coverage(*img_, "light");
  int lit = 0;
  const char* rgb[3] = {"R", "G", "B"};
  for (size_t i = 0; i < cov.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      double e = ch(std::string("emission.") + rgb[c])[i];
      EXPECT_LE(std::abs(e - Ke[c] * cov[i]), kRel * Ke[c]) << "pixel " << i % kW << "," << i / kW << " channel " << c
                                                            << ": emission " << e << ", light coverage " << cov[i];
      EXPECT_LE(e, ch(rgb[c])[i] * (1 + kRel)) << "emission exceeds the beauty";
    }
    lit += cov[i] > 0;
  }
  EXPECT_GT(lit, 2) << "the light should be seen by the camera";
}

struct Expected {
  double albedo[3];
  double normal[3];
  int axis;       // which coordinate of P is fixed on the surface (-1: none)
  double lo, hi;  // its range
};

// cornell-box.obj / .mtl: materials, inward normals and planes of the room's surfaces.
const std::map<std::string, Expected> kBox = {
    {"floor", {{0.725, 0.71, 0.68}, {0, 1, 0}, 1, 0.0, 0.0}},
    {"ceiling", {{0.725, 0.71, 0.68}, {0, -1, 0}, 1, 548.8, 548.8}},
    {"back_wall", {{0.725, 0.71, 0.68}, {0, 0, -1}, 2, 559.2, 559.2}},
    {"left_wall", {{0.63, 0.065, 0.05}, {-1, 0, 0}, 0, 549.6, 556.0}},  // not quite planar: 0.47°
    {"right_wall", {{0.14, 0.45, 0.091}, {1, 0, 0}, 0, 0.0, 0.0}},
    {"short_block", {{0.725, 0.71, 0.68}, {0, 0, 0}, -1, 0, 0}},
    {"tall_block", {{0.725, 0.71, 0.68}, {0, 0, 0}, -1, 0, 0}},
    {"light", {{0.78, 0.78, 0.78}, {0, -1, 0}, 1, 548.7, 548.7}},
};

TEST_F(Channels, AlbedoNormalPositionDepth) {
  const auto &A = ch("A"), &depth = ch("depth.Z");
  const double cam[3] = {278, 273, -800};  // looking along +z: depth = P.z + 800
  const char* P_[3] = {"P.X", "P.Y", "P.Z"};
  const char* N_[3] = {"N.X", "N.Y", "N.Z"};
  const char* alb[3] = {"albedo.R", "albedo.G", "albedo.B"};
  const auto names = object_names();
  int hits = 0, misses = 0;
  std::map<std::string, int> interior_count;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      size_t i = size_t(y) * kW + x;
      std::string at = " at pixel " + std::to_string(x) + "," + std::to_string(y);
      ASSERT_GE(A[i], 0.f);
      ASSERT_LE(A[i], 1.f);
      if (A[i] == 0.f) {
        ++misses;
        EXPECT_TRUE(std::isinf(depth[i]) && depth[i] > 0) << "depth " << depth[i] << at;
        EXPECT_EQ(ch("R")[i], 0.f) << "no environment: an escaped pixel is black" << at;
        continue;
      }
      ++hits;
      double P[3], N[3], n2 = 0, facing = 0;
      for (int k = 0; k < 3; ++k) {
        P[k] = ch(P_[k])[i];
        N[k] = ch(N_[k])[i];
        n2 += N[k] * N[k];
        facing += N[k] * (cam[k] - P[k]);
        EXPECT_GE(ch(alb[k])[i], 0.f) << at;
        EXPECT_LE(ch(alb[k])[i], 1.f) << at;
      }
      // Depth is the distance along the view axis; both channels are means over the same hits and
      // depth is linear in P, so the identity holds per pixel.
      expect_close(depth[i], P[2] - cam[2], "depth vs P" + at);
      // A mean of unit normals is at most unit length; the camera sees the front of every surface.
      EXPECT_LE(std::sqrt(n2), 1.0 + 1e-5) << at;
      EXPECT_GT(facing, 0.0) << "N faces away from the camera" << at;
      uint32_t id = ids()[i];
      if (id == film::kBackgroundId) continue;
      ASSERT_LT(id, names.size()) << at;
      if (!interior(x, y, id) || A[i] != 1.f) continue;
      const Expected& e = kBox.at(names[id]);
      ++interior_count[names[id]];
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(ch(alb[k])[i], e.albedo[k], 1e-6) << names[id] << " albedo" << at;
      if (e.axis >= 0) {
        EXPECT_NEAR(std::sqrt(n2), 1.0, 1e-4) << names[id] << " is planar: its mean normal is unit" << at;
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(N[k], e.normal[k], 0.02) << names[id] << " normal" << at;
        EXPECT_GE(P[e.axis], e.lo - 0.01) << names[id] << at;
        EXPECT_LE(P[e.axis], e.hi + 0.01) << names[id] << at;
      }
    }
  EXPECT_GT(hits, kW * kH / 2);
  for (const auto& [name, e] : kBox)
    if (name != "light") {  // the light is a sliver at 64x64
      EXPECT_GT(interior_count[name], 0) << name << " is never seen well inside";
    }
  std::printf("[channels] %d pixels hit, %d escaped\n", hits, misses);
}

TEST_F(Channels, ObjectIdsIndexTheNamesInTheHeader) {
  const auto names = object_names();
  std::set<std::string> expected;
  for (const auto& [name, e] : kBox) expected.insert(name);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), expected);
  const auto& A = ch("A");
  std::set<uint32_t> seen;
  for (size_t i = 0; i < ids().size(); ++i) {
    uint32_t id = ids()[i];
    // The id covering most of the pixel; escaped samples count for the background.
    if (A[i] < 0.5f) {
      EXPECT_EQ(id, film::kBackgroundId) << "pixel " << i;
    }
    if (A[i] == 1.f) {
      EXPECT_NE(id, film::kBackgroundId) << "pixel " << i;
    }
    if (id != film::kBackgroundId) {
      ASSERT_LT(id, names.size()) << "pixel " << i;
      seen.insert(id);
    }
  }
  EXPECT_EQ(seen.size(), names.size()) << "every object of the box is visible";
  // The float copy of the id channel agrees with the integer one.
  const auto& idf = ch("IndexOB.X");
  for (size_t i = 0; i < ids().size(); ++i)
    if (ids()[i] != film::kBackgroundId) {
      EXPECT_EQ(idf[i], float(ids()[i]));
    }
}

TEST_F(Channels, CryptomatteManifestNamesEveryObject) {
  const std::string key = "cryptomatte/" + film::cryptomatte_layer_key("CryptoObject");
  ASSERT_TRUE(img_->attributes.count(key + "/name")) << "no " << key << "/name";
  EXPECT_EQ(img_->attributes.at(key + "/name"), "CryptoObject");
  EXPECT_EQ(img_->attributes.at(key + "/hash"), "MurmurHash3_32");
  EXPECT_EQ(img_->attributes.at(key + "/conversion"), "uint32_to_float32");
  json manifest = json::parse(img_->attributes.at(key + "/manifest"));
  const auto names = object_names();
  for (const std::string& n : names) {
    ASSERT_TRUE(manifest.contains(n)) << "manifest lacks " << n << ": " << manifest.dump();
    EXPECT_EQ(manifest[n], film::cryptomatte_manifest_hex(film::cryptomatte_hash(n))) << n;
  }
  // Rank 0 of a pixel well inside one object is that object with full coverage.
  const auto &r0 = ch("CryptoObject00.R"), &c0 = ch("CryptoObject00.G");
  int checked = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      size_t i = size_t(y) * kW + x;
      uint32_t id = ids()[i];
      if (id == film::kBackgroundId || !interior(x, y, id) || ch("A")[i] != 1.f) continue;
      ++checked;
      EXPECT_EQ(r0[i], film::cryptomatte_id_float(film::cryptomatte_hash(names[id]))) << names[id];
      EXPECT_EQ(c0[i], 1.f) << names[id];
    }
  EXPECT_GT(checked, kW * kH / 4);
}

}  // namespace
}  // namespace nytr::test

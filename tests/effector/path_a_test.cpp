// Path A end to end: the real nytr-effect on the bundled soda can (the can where the camera puts it,
// outlines at its silhouette, toon bands on its body, the label on it) and on bad input (exit codes,
// messages naming the file and place, nothing written).
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "film/effect_frame.h"
#include "nytr_test.h"

namespace nytr::test {
namespace {

using json = nlohmann::json;

ToolRun effect(const std::vector<std::string>& args) { return run_tool(NYTR_EFFECT_BIN, args); }
ToolRun irradiance(const std::vector<std::string>& args) { return run_tool(NYTR_IRRADIANCE_BIN, args); }

std::string can_dir() { return source_dir() + "/pipelines/scenes/soda-can"; }

// The scene's camera (soda-can.json), to find where world points land on the image.
struct Projector {
  Vec3 pos{0, 10, 32}, fwd, right, up;
  float tan_half = std::tan(glm::radians(15.f));
  int w, h;
  Projector(int w_, int h_) : w(w_), h(h_) {
    fwd = glm::normalize(Vec3(0, 6, 0) - pos);
    right = glm::normalize(glm::cross(fwd, Vec3(0, 1, 0)));
    up = glm::cross(right, fwd);
  }
  Vec2 pixel(const Vec3& p) const {
    Vec3 d = p - pos;
    float z = glm::dot(d, fwd);
    float nx = glm::dot(d, right) / (z * tan_half * float(w) / float(h)), ny = glm::dot(d, up) / (z * tan_half);
    return Vec2((nx + 1.f) * 0.5f * float(w), (1.f - ny) * 0.5f * float(h));
  }
};

class PathA : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* m : {"soda-can", "ground"}) {
      ToolRun r = mesh({"-q", can_dir() + "/" + m + ".obj", "-o", dir_ / (std::string(m) + ".nyg")});
      ASSERT_EQ(r.code, 0) << r.err;
    }
  }
  // Renders the bundled scene at W x H with extra arguments; expects success and a clean stderr.
  film::ExrImage render_can(const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {can_dir() + "/soda-can.json",
                                     "-q",
                                     "--size",
                                     std::to_string(W) + "x" + std::to_string(H),
                                     "--set",
                                     "objects.0.geometry=" + json(dir_ / "soda-can.nyg").dump(),
                                     "--set",
                                     "objects.1.geometry=" + json(dir_ / "ground.nyg").dump(),
                                     "-o",
                                     dir_ / (name + ".exr")};
    args.insert(args.end(), extra.begin(), extra.end());
    ToolRun r = effect(args);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "");
    EXPECT_TRUE(fs::exists(dir_ / (name + ".png")));
    return film::read_exr(dir_ / (name + ".exr"));
  }
  uint32_t can_id(const film::ExrImage& img) {
    json names = json::parse(img.attributes.at("nytr/object_names"));
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == "can") return uint32_t(i);
    ADD_FAILURE() << "no object 'can' in " << names.dump();
    return 0;
  }
  Color beauty(const film::ExrImage& img, int x, int y) {
    size_t i = size_t(y) * size_t(img.width) + size_t(x);
    return Color(channel(img, "R")[i], channel(img, "G")[i], channel(img, "B")[i]);
  }
  uint32_t object(const film::ExrImage& img, int x, int y) {
    return img.uint_channels.at("IndexOB.X")[size_t(y) * size_t(img.width) + size_t(x)];
  }
  // First pixel of the can from the left on row y.
  int left_edge(const film::ExrImage& img, int y) {
    uint32_t can = can_id(img);
    for (int x = 0; x < img.width; ++x)
      if (object(img, x, y) == can) return x;
    return -1;
  }
  static constexpr int W = 240, H = 180;
  ScratchDir dir_;
};

TEST_F(PathA, TheCanIsWhereTheCameraPutsIt) {
  film::ExrImage img = render_can("can");
  ASSERT_EQ(img.width, W);
  EXPECT_EQ(img.attributes.at("nytr/renderer"), "nytr-effect (path A: Whitted)");
  for (const char* c :
       {"R", "G", "B", "A", "depth.Z", "N.X", "P.Y", "albedo.R", "direct.R", "indirect.R", "emission.R"})
    EXPECT_TRUE(img.channels.count(c)) << c;
  uint32_t can = can_id(img);
  Projector cam(W, H);
  // The can's axis, at mid-height and near top and bottom, is the can; a point beside it is not.
  for (float y : {1.5f, 6.f, 11.f}) {
    Vec2 p = cam.pixel(Vec3(0, y, 3.3f));
    EXPECT_EQ(object(img, int(p.x), int(p.y)), can) << "height " << y;
  }
  Vec2 beside = cam.pixel(Vec3(6.f, 6.f, 0.f));
  EXPECT_NE(object(img, int(beside.x), int(beside.y)), can);
  // Its silhouette at mid-height is where the radius projects (within the outline-free 1-pixel
  // discretisation of the edge).
  Vec2 mid = cam.pixel(Vec3(0, 6, 0));
  int edge = left_edge(img, int(mid.y));
  // The silhouette of a cylinder of radius r seen from distance D is r D / sqrt(D^2 - r^2) wide.
  float D = glm::length(Vec3(0, 10, 32) - Vec3(0, 6, 0)), r = 3.3f;
  float expected = cam.pixel(Vec3(-r * D / std::sqrt(D * D - r * r), 6, 0)).x;
  EXPECT_NEAR(float(edge), expected, 2.f);
  // The label (label.png, made by make_can.py): its white band faces the camera below the name
  // (label rows 148-163, body height 4.9), red above the band (row 50, height 9.3).
  Color white = beauty(img, int(mid.x) - 12, int(cam.pixel(Vec3(0, 4.9f, 3.3f)).y));
  Color red = beauty(img, int(mid.x), int(cam.pixel(Vec3(0, 9.3f, 3.3f)).y));
  EXPECT_GT(white.g, 0.1f) << white.r << " " << white.g << " " << white.b;
  EXPECT_GT(white.g, 0.7f * white.r) << white.r << " " << white.g << " " << white.b;
  EXPECT_GT(red.r, 3.f * red.g) << red.r << " " << red.g << " " << red.b;
  // Alpha: the whole frame is covered by can, ground or nothing above the horizon.
  EXPECT_EQ(channel(img, "A")[size_t(mid.y) * W + size_t(mid.x)], 1.f);
}

TEST_F(PathA, OutlinesAtTheSilhouette) {
  film::ExrImage with = render_can("with");
  film::ExrImage without = render_can("without", {"--set", "materials.can.output=\"rim\""});
  Projector cam(W, H);
  int checked = 0;
  for (float wy : {3.f, 5.f, 8.f, 10.f}) {
    int y = int(cam.pixel(Vec3(0, wy, 3.3f)).y);
    int e = left_edge(with, y);
    ASSERT_GE(e, 0);
    ASSERT_EQ(e, left_edge(without, y));  // the outline changes colours, not visibility
    // Width 2.5: full ink on the edge pixel and the next (D = 0, 1), half on the third; untouched
    // further in. The ink is [0.02, 0.02, 0.04].
    for (int k = 0; k < 2; ++k) {
      Color c = beauty(with, e + k, y);
      EXPECT_NEAR(c.r, 0.02f, 1e-4f) << "row " << y << " +" << k;
      EXPECT_NEAR(c.b, 0.04f, 1e-4f);
      EXPECT_GT(luminance(beauty(without, e + k, y)), 0.02f);
    }
    Color half = beauty(with, e + 2, y), bare = beauty(without, e + 2, y);
    EXPECT_NEAR(half.r, 0.5f * bare.r + 0.01f, 1e-4f);
    EXPECT_EQ(beauty(with, e + 6, y), beauty(without, e + 6, y));
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST_F(PathA, ToonBandsOnTheBody) {
  // Hard bands, no highlight, no rim, one sample per pixel: along a row through the red part of
  // the label the can takes at most three colours (the bands) away from its outline, and more
  // without the toon node.
  std::vector<std::string> flat = {"--spp", "1",
                                   "--set", "materials.can.nodes.toon.softness=0",
                                   "--set", "materials.can.nodes.paint.specular=0",
                                   "--set", "materials.can.nodes.rim.intensity=0"};
  film::ExrImage toon = render_can("toon", flat);
  flat.insert(flat.end(), {"--set", "materials.can.nodes.rim.input=\"paint\""});
  film::ExrImage smooth = render_can("smooth", flat);
  Projector cam(W, H);
  int y = int(cam.pixel(Vec3(0, 9.3f, 3.3f)).y);
  // Number of levels of R along the row: values closer than 1e-4 are one level (the label's
  // bilinear lookup of equal texels is equal only to float rounding).
  auto colours = [&](const film::ExrImage& img) {
    std::vector<float> r;
    int e = left_edge(img, y);
    uint32_t can = can_id(img);
    for (int x = e + 4; x < img.width && object(img, x + 4, y) == can; ++x) r.push_back(beauty(img, x, y).r);
    std::sort(r.begin(), r.end());
    size_t levels = r.empty() ? 0 : 1;
    for (size_t i = 1; i < r.size(); ++i) levels += r[i] - r[i - 1] > 1e-4f;
    EXPECT_GT(r.size(), 30u);
    return levels;
  };
  auto t = colours(toon), sm = colours(smooth);
  EXPECT_LE(t, 3u);
  EXPECT_GE(t, 2u);
  EXPECT_GT(sm, 10u);
}

TEST_F(PathA, PathBRendersTheCansLight) {
  // nytr-render on the same scene renders the light-integration nodes beneath the effects.
  ToolRun r = render({can_dir() + "/soda-can.json", "-q", "--size", "96x72", "--spp", "4", "--set",
                      "objects.0.geometry=" + json(dir_ / "soda-can.nyg").dump(), "--set",
                      "objects.1.geometry=" + json(dir_ / "ground.nyg").dump(), "-o", dir_ / "b.exr"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  film::ExrImage b = film::read_exr(dir_ / "b.exr");
  Projector cam(96, 72);
  Vec2 mid = cam.pixel(Vec3(0, 6, 3.3f));
  EXPECT_EQ(object(b, int(mid.x), int(mid.y)), can_id(b));
}

// Direct light from a point light on diffuse surfaces is the same quantity in path A and path B
// (whitted.h): with one point light and nothing else, next-event estimation is exact per sample, so
// the two images differ only because their samples sit at different places inside each pixel. The
// bound is therefore the light's variation across a pixel, measured by the neighbouring pixels.
TEST_F(PathA, DirectLightEqualsThePhysicalRenderers) {
  json s = json::parse(slurp(can_dir() + "/soda-can.json"));
  s["objects"][0]["geometry"] = dir_ / "soda-can.nyg";
  s["objects"][1]["geometry"] = dir_ / "ground.nyg";
  s["lights"] = json::array({s["lights"][0]});  // the key point light only
  s["materials"] =
      json::parse(R"({"can": {"nodes": {"d": {"type": "lambert", "color": [0.7, 0.3, 0.2]}}, "output": "d"},
                                   "lid": {"nodes": {"d": {"type": "lambert", "color": 0.6}}, "output": "d"},
                                   "ground": {"nodes": {"d": {"type": "lambert", "color": 0.5}}, "output": "d"}})");
  write_text(dir_ / "direct.json", s.dump());
  ToolRun ra = effect({dir_ / "direct.json", "-q", "--size", "64x48", "-o", dir_ / "a.exr"});
  ToolRun rb = render({dir_ / "direct.json", "-q", "--size", "64x48", "--spp", "16", "-o", dir_ / "b.exr"});
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  film::ExrImage a = film::read_exr(dir_ / "a.exr"), b = film::read_exr(dir_ / "b.exr");
  const auto &da = channel(a, "direct.R"), &db = channel(b, "direct.R");
  const auto& ids = a.uint_channels.at("IndexOB.X");
  int compared = 0;
  for (int y = 1; y + 1 < a.height; ++y)
    for (int x = 1; x + 1 < a.width; ++x) {
      size_t i = size_t(y) * size_t(a.width) + size_t(x);
      const size_t nb[4] = {i - 1, i + 1, i - size_t(a.width), i + size_t(a.width)};
      bool interior = ids[i] != film::kBackgroundId;
      float spread = 0.f;
      for (size_t j : nb) {
        interior = interior && ids[j] == ids[i];
        spread = std::max(spread, std::abs(da[j] - da[i]));
      }
      // Shadow edges are discontinuities inside a pixel: leave pixels next to one out.
      if (!interior || spread > 0.25f * da[i]) continue;
      EXPECT_NEAR(da[i], db[i], spread + 1e-6f * da[i]) << x << "," << y;
      ++compared;
    }
  EXPECT_GT(compared, 1000);
}

TEST_F(PathA, ListsAndDescribesEffectNodes) {
  ToolRun r = effect({"--list", "nodes"});
  EXPECT_EQ(r.code, 0);
  for (const char* n : {"toon_ramp", "posterize", "shadow_emphasis", "indirect_boost", "rim", "tint", "multiply",
                        "screen", "overlay", "hatching", "halftone", "outline"})
    EXPECT_NE(r.out.find(std::string(n) + " "), std::string::npos) << n;
  r = effect({"--describe", "outline"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("clamp01(width - D)"), std::string::npos) << r.out;
}

// ---- path C, cached ----------------------------------------------------------------------------------

class PathC : public PathA {
 protected:
  std::vector<std::string> geometry_sets() {
    return {"--set",  "objects.0.geometry=" + json(dir_ / "soda-can.nyg").dump(),
            "--set",  "objects.1.geometry=" + json(dir_ / "ground.nyg").dump(),
            "--size", "96x72"};
  }
  // nytr-render's frame of the can with the light breakdown (or without, `fx` false).
  std::string frame(bool fx = true) {
    std::string out = dir_ / (fx ? "frame.exr" : "plain-frame.exr");
    std::vector<std::string> args = {can_dir() + "/soda-can.json", "-q", "--spp", "4", "-o", out};
    for (const auto& a : geometry_sets()) args.push_back(a);
    if (fx) args.insert(args.end(), {"--set", "film.effect_channels=true"});
    ToolRun r = render(args);
    EXPECT_EQ(r.code, 0) << r.err;
    return out;
  }
  ToolRun cached(const std::string& frame_path, const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {can_dir() + "/soda-can.json", "-q", "--physical", frame_path, "-o", out};
    for (const auto& a : geometry_sets()) args.push_back(a);
    args.insert(args.end(), extra.begin(), extra.end());
    return effect(args);
  }
};

// `out`'s beauty (neutral effects: the root's total, direct + indirect + emission of the breakdown)
// against the frame's: the effect part stores the breakdown in half floats, each of the non-negative
// parts within 2^-11 of its value, so their sum is within 2^-11 of the beauty (2^-10 with the float
// sums); A is the frame's own.
void expect_beauty_from_breakdown(const film::ExrImage& frame, const film::ExrImage& out) {
  for (const char* ch : {"R", "G", "B", "A"}) {
    const auto &x = channel(frame, ch), &y = channel(out, ch);
    ASSERT_EQ(x.size(), y.size());
    const float rel = ch[0] == 'A' ? 0.f : 1.f / 1024.f;
    int bad = 0;
    for (size_t i = 0; i < x.size(); ++i)
      if (!(std::abs(y[i] - x[i]) <= rel * x[i]) && bad++ < 5)
        ADD_FAILURE() << ch << " " << i << ": " << y[i] << " vs " << x[i];
  }
}

TEST_F(PathC, NeutralEffectsGiveTheFramesBeauty) {
  std::string f = frame();
  // The can's effects replaced by a tint of amount 0 (out = in), the other materials without effects.
  ToolRun r = cached(f, dir_ / "c.exr",
                     {"--set", R"(materials.can.nodes.ink={"type": "tint", "input": "paint", "amount": 0})", "--set",
                      "materials.lid.output=\"metal\"", "--set", "materials.ground.output=\"floor\""});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  film::ExrImage a = film::read_exr(f), c = film::read_exr(dir_ / "c.exr");
  EXPECT_EQ(c.attributes.at("nytr/renderer"), "nytr-effect (path C: cached)");
  // The output is the effected beauty; the frame keeps every other channel.
  EXPECT_EQ(c.channels.size(), 4u);
  expect_beauty_from_breakdown(a, c);
}

// The re-tune needs no --size: nytr-effect --physical renders at the frame's size, read from its
// header (the scene file says 480x360, the frame is 96x72).
TEST_F(PathC, TakesTheSizeFromTheFrame) {
  std::string f = frame();
  std::vector<std::string> args = {can_dir() + "/soda-can.json", "-q", "--physical", f, "-o", dir_ / "s.exr"};
  std::vector<std::string> sets = geometry_sets();
  args.insert(args.end(), sets.begin(), sets.end() - 2);  // without --size
  ToolRun r = effect(args);
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage out = film::read_exr(dir_ / "s.exr");
  EXPECT_EQ(out.width, 96);
  EXPECT_EQ(out.height, 72);
}

TEST_F(PathC, RetunedEffectsWithoutRendering) {
  std::string f = frame();
  ToolRun r = cached(f, dir_ / "c.exr");
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage a = film::read_exr(f), c = film::read_exr(dir_ / "c.exr");
  Projector cam(96, 72);
  int y = int(cam.pixel(Vec3(0, 8, 3.3f)).y);
  int e = left_edge(a, y);  // the can's silhouette in the frame (the output holds the beauty only)
  ASSERT_GE(e, 0);
  // The outline at the silhouette: all ink one pixel in; the silhouette pixel, shared with the
  // ground, has ink in the can's share of it.
  Color ink = beauty(c, e + 1, y);
  EXPECT_NEAR(ink.r, 0.02f, 1e-4f);
  EXPECT_NEAR(ink.b, 0.04f, 1e-4f);
  EXPECT_GT(luminance(beauty(a, e + 1, y)), 0.02f);
  EXPECT_LT(luminance(beauty(c, e, y)), luminance(beauty(a, e, y)));
  // Another effect parameter is not another scene: re-tuning is accepted, and changes the can.
  r = cached(f, dir_ / "c5.exr", {"--set", "materials.can.nodes.toon.bands=6"});
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage c5 = film::read_exr(dir_ / "c5.exr");
  int differ = 0;
  for (size_t i = 0; i < channel(c, "R").size(); ++i) differ += channel(c, "R")[i] != channel(c5, "R")[i];
  EXPECT_GT(differ, 50);
}

TEST_F(PathC, RefusesAnotherSceneAndMissingChannels) {
  std::string f = frame(), plain = frame(false);
  fs::create_directories(dir_ / "out");
  ToolRun r = cached(f, dir_ / "out/c.exr", {"--set", "camera.fov=50"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("different scene"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("camera"), std::string::npos) << r.err;
  r = cached(f, dir_ / "out/c.exr", {"--set", "materials.can.nodes.paint.exponent=10"});
  EXPECT_EQ(r.code, 3) << "a physical parameter changed: " << r.err;
  r = cached(plain, dir_ / "out/c.exr");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("channel fx."), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("film.effect_channels=true"), std::string::npos) << r.err;
  r = cached(dir_ / "none.exr", dir_ / "out/c.exr");
  EXPECT_EQ(r.code, 3);
  for (const auto& e : fs::directory_iterator(dir_ / "out")) ADD_FAILURE() << "left behind: " << e.path();
}

// ---- path C live: the physical tiles in-process, then the cached path's effects -----------------------

class PathCLive : public PathC {
 protected:
  // nytr-effect --live at frame()'s physical sampling (film.spp 4, the scene's seed).
  ToolRun live(const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {can_dir() + "/soda-can.json", "-q", "--live", "--set", "film.spp=4", "-o", out};
    for (const auto& a : geometry_sets()) args.push_back(a);
    args.insert(args.end(), extra.begin(), extra.end());
    return effect(args);
  }
  // Every channel of `b` equals `a`'s within `tol` (relative); returns the channels compared.
  int expect_same(const film::ExrImage& a, const film::ExrImage& b, float tol) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    int compared = 0;
    for (const auto& [name, x] : a.channels) {
      if (name.starts_with("Crypto")) continue;  // derived from the ids, compared below
      auto it = b.channels.find(name);
      if (it == b.channels.end()) {
        ADD_FAILURE() << "channel " << name << " missing";
        continue;
      }
      const std::vector<float>& y = it->second;
      EXPECT_EQ(x.size(), y.size()) << name;
      int bad = 0;
      for (size_t i = 0; i < std::min(x.size(), y.size()); ++i)
        if (!(x[i] == y[i] || std::abs(x[i] - y[i]) <= tol * (1.f + std::abs(x[i]))) && bad++ < 5)
          ADD_FAILURE() << name << " pixel " << i << ": " << x[i] << " vs " << y[i];
      ++compared;
    }
    return compared;
  }
};

TEST_F(PathCLive, EqualsRenderThenCachedPerPixel) {
  std::string f = frame();
  ToolRun r = cached(f, dir_ / "c.exr");
  ASSERT_EQ(r.code, 0) << r.err;
  r = live(dir_ / "l.exr");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::exists(dir_ / "l.png"));
  film::ExrImage frame_img = film::read_exr(f), c = film::read_exr(dir_ / "c.exr"), l = film::read_exr(dir_ / "l.exr");
  EXPECT_EQ(l.attributes.at("nytr/renderer"), "nytr-effect (path C: live)");
  EXPECT_EQ(l.attributes.at("nytr/physical_spp"), "4");
  EXPECT_EQ(l.attributes.at("nytr/light_queries"), "0");  // no mirror, no glass: nothing followed
  // Same samples, same effect record (the EXR's effect part is Film::effect_frame's bits), same
  // effects: the same image, bit for bit.
  EXPECT_EQ(expect_same(c, l, 0.f), 4);
  // Not vacuous: the effects changed the physical beauty (outline, toon bands).
  int differ = 0;
  for (size_t i = 0; i < channel(l, "R").size(); ++i)
    differ += std::abs(channel(l, "R")[i] - channel(frame_img, "R")[i]) > 1e-3f;
  EXPECT_GT(differ, 50);
  // Re-tuned effects follow in live as in cached.
  ToolRun c6 = cached(f, dir_ / "c6.exr", {"--set", "materials.can.nodes.toon.bands=6"});
  ASSERT_EQ(c6.code, 0) << c6.err;
  ToolRun l6 = live(dir_ / "l6.exr", {"--set", "materials.can.nodes.toon.bands=6"});
  ASSERT_EQ(l6.code, 0) << l6.err;
  EXPECT_EQ(expect_same(film::read_exr(dir_ / "c6.exr"), film::read_exr(dir_ / "l6.exr"), 0.f), 4);
  // And so does the filter: it runs on the same record before the effects.
  ToolRun cf = cached(f, dir_ / "cf.exr", {"--filter"});
  ASSERT_EQ(cf.code, 0) << cf.err;
  ToolRun lf = live(dir_ / "lf.exr", {"--filter"});
  ASSERT_EQ(lf.code, 0) << lf.err;
  const film::ExrImage cfi = film::read_exr(dir_ / "cf.exr"), lfi = film::read_exr(dir_ / "lf.exr");
  EXPECT_EQ(lfi.attributes.at("nytr/filter"), "a-trous");
  EXPECT_EQ(expect_same(cfi, lfi, 0.f), 4);
  int filtered = 0;
  for (size_t i = 0; i < channel(lfi, "R").size(); ++i)
    filtered += std::abs(channel(lfi, "R")[i] - channel(l, "R")[i]) > 1e-3f;
  EXPECT_GT(filtered, 50);  // not vacuous: the filter changed the image
}

// Path C's row passes (outline, effects, the filter: core/parallel.h) and live's physical tiles give
// the same bits for any thread count.
TEST_F(PathCLive, TheImageDoesNotDependOnTheThreadCount) {
  std::string f = frame();
  std::vector<film::ExrImage> filtered, lived;
  for (const char* threads : {"1", "2", "3"}) {
    const std::string c = dir_ / (std::string("c") + threads + ".exr");
    ToolRun r = cached(f, c, {"--filter", "--threads", threads});
    ASSERT_EQ(r.code, 0) << r.err;
    filtered.push_back(film::read_exr(c));
    const std::string l = dir_ / (std::string("l") + threads + ".exr");
    r = live(l, {"--threads", threads});
    ASSERT_EQ(r.code, 0) << r.err;
    lived.push_back(film::read_exr(l));
  }
  for (size_t k = 1; k < filtered.size(); ++k) {
    EXPECT_EQ(expect_same(filtered[0], filtered[k], 0.f), 4) << k;
    EXPECT_EQ(expect_same(lived[0], lived[k], 0.f), 4) << k;
  }
}

TEST_F(PathCLive, NeutralEffectsGiveThePhysicalBeauty) {
  std::string f = frame();
  ToolRun r =
      live(dir_ / "l.exr", {"--set", R"(materials.can.nodes.ink={"type": "tint", "input": "paint", "amount": 0})",
                            "--set", "materials.lid.output=\"metal\"", "--set", "materials.ground.output=\"floor\""});
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage a = film::read_exr(f), l = film::read_exr(dir_ / "l.exr");
  EXPECT_EQ(l.channels.size(), 4u);
  expect_beauty_from_breakdown(a, l);
}

// A mirror beside the can: live shows the can's toon bands in it (what path A shows), cached and
// the physical frame show its physical light there.
TEST_F(PathCLive, EffectsAreSeenInMirrors) {
  {
    // A 12 x 16 quad at (9, 8, -2) facing the camera and the can (normal (-1, 0, 0.6)).
    const Vec3 n = glm::normalize(Vec3(-1, 0, 0.6f)), t(n.z, 0, -n.x), c(9, 8, -2);
    std::string obj;
    for (auto [a, b] : {std::pair{-6.f, -8.f}, {6.f, -8.f}, {6.f, 8.f}, {-6.f, 8.f}}) {
      Vec3 v = c + a * t + Vec3(0, b, 0);
      obj += "v " + std::to_string(v.x) + " " + std::to_string(v.y) + " " + std::to_string(v.z) + "\n";
    }
    write_text(dir_ / "mirror.obj", obj + "f 1 2 3 4\n");
    ASSERT_EQ(mesh({"-q", dir_ / "mirror.obj", "-o", dir_ / "mirror.nyg"}).code, 0);
  }
  json scene = json::parse(std::ifstream(can_dir() + "/soda-can.json"));
  scene["objects"][0]["geometry"] = std::string(dir_ / "soda-can.nyg");
  scene["objects"][1]["geometry"] = std::string(dir_ / "ground.nyg");
  scene["objects"].push_back(
      {{"name", "mirror"}, {"geometry", std::string(dir_ / "mirror.nyg")}, {"material", "mirror"}});
  // A grey lambert under a hard two-band toon ramp: effect = 0.5 x {0.2, 1}, seen in a 0.9 mirror as
  // 0.09 or 0.45 per effect sample, so a pixel (4 samples) is 0.09 + 0.09 k, k = 0..4, grey.
  const json toon = {
      {"nodes",
       {{"paint", {{"type", "lambert"}, {"color", 0.5}}},
        {"toon", {{"type", "toon_ramp"}, {"input", "paint"}, {"bands", 2}, {"dark", 0.2}, {"light", 1}}}}},
      {"output", "toon"}};
  scene["materials"]["can"] = toon;
  scene["materials"]["lid"] = toon;
  scene["materials"]["mirror"] = {{"nodes", {{"m", {{"type", "mirror"}, {"color", 0.9}}}}}, {"output", "m"}};
  scene["film"] = {{"width", 96}, {"height", 72}, {"spp", 16}};
  const std::string file = dir_ / "mirror-scene.json";
  write_text(file, scene.dump());
  // pt, and the irradiance cache (baked in the preparation pass), whose light queries answer the
  // mirror from its cache.
  for (const std::string integrator :
       {R"(integrator={"type": "pt"})", R"(integrator={"type": "irrcache", "indirect": {"accuracy": 0.5}})"}) {
    SCOPED_TRACE(integrator);
    ToolRun r = render({file, "-q", "--set", integrator, "--set", "film.effect_channels=true", "-o", dir_ / "mf.exr"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = effect({file, "-q", "--set", integrator, "--physical", dir_ / "mf.exr", "-o", dir_ / "mc.exr"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = effect({file, "-q", "--set", integrator, "--live", "-o", dir_ / "ml.exr"});
    ASSERT_EQ(r.code, 0) << r.err;
    film::ExrImage f = film::read_exr(dir_ / "mf.exr"), c = film::read_exr(dir_ / "mc.exr"),
                   l = film::read_exr(dir_ / "ml.exr");
    EXPECT_GT(std::stoi(l.attributes.at("nytr/specular_pixels")), 50);
    const uint32_t mirror = 3;  // material ids in name order: can, ground, lid, mirror
    ASSERT_EQ(json::parse(f.attributes.at("nytr/material_names"))[mirror], "mirror");
    auto toon_pixels = [&](const film::ExrImage& img) {
      int n = 0;
      for (size_t i = 0; i < f.uint_channels.at("IndexMA.X").size(); ++i) {
        if (f.uint_channels.at("IndexMA.X")[i] != mirror) continue;
        const float R = channel(img, "R")[i], G = channel(img, "G")[i], B = channel(img, "B")[i];
        const float k = (R - 0.09f) / 0.09f;
        n += std::abs(k - std::round(k)) < 2e-3f && k > -0.5f && k < 4.5f && std::abs(G - R) < 1e-5f &&
             std::abs(B - R) < 1e-5f;
      }
      return n;
    };
    EXPECT_GT(toon_pixels(l), 40);  // the can in the mirror, toon-shaded
    EXPECT_LT(toon_pixels(c), 3);   // cached: the mirror shows the can's physical light
    EXPECT_LT(toon_pixels(f), 3);
    // Neutral effects: the mirror shows the physical light, estimated anew (the same within noise).
    json neutral = {{"nodes",
                     {{"paint", {{"type", "lambert"}, {"color", 0.5}}},
                      {"t", {{"type", "tint"}, {"input", "paint"}, {"amount", 0}}}}},
                    {"output", "t"}};
    r = effect({file, "-q", "--set", integrator, "--live", "--set", "materials.can=" + neutral.dump(), "--set",
                "materials.lid=" + neutral.dump(), "--set", "materials.ground.output=\"floor\"", "-o",
                dir_ / "mn.exr"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = render({file, "-q", "--set", integrator, "--set", "materials.can=" + neutral.dump(), "--set",
                "materials.lid=" + neutral.dump(), "--set", "materials.ground.output=\"floor\"", "-o",
                dir_ / "mp.exr"});
    ASSERT_EQ(r.code, 0) << r.err;
    film::ExrImage n = film::read_exr(dir_ / "mn.exr"), p = film::read_exr(dir_ / "mp.exr");
    EXPECT_GT(std::stoi(n.attributes.at("nytr/specular_pixels")), 50);
    double sum_n = 0, sum_p = 0;
    int count = 0, differ = 0;
    for (size_t i = 0; i < f.uint_channels.at("IndexMA.X").size(); ++i) {
      if (f.uint_channels.at("IndexMA.X")[i] != mirror) continue;
      sum_n += channel(n, "G")[i];
      sum_p += channel(p, "G")[i];
      differ += channel(n, "G")[i] != channel(p, "G")[i];
      ++count;
    }
    ASSERT_GT(count, 300);
    EXPECT_GT(differ, 50);  // not vacuous: the mirror's light was estimated again
    EXPECT_NEAR(sum_n / count, sum_p / count, 0.03 * sum_p / count);
  }
}

// The scene's integrator is the irradiance cache (irrcache writes the light breakdown): baked by
// nytr-irradiance and read from its .nyi, or baked in the preparation pass when the scene names no
// file. Live equals nytr-render + cached on the same samples bit for bit, with the scene's effects
// and with neutral ones, whose image is the frame's beauty.
TEST_F(PathCLive, TheIrradianceCacheIsTheIndirectModule) {
  const std::string cache = dir_ / "can.nyi";
  std::vector<std::string> bake = {can_dir() + "/soda-can.json", "-q", "-o", cache};
  for (const auto& a : geometry_sets()) bake.push_back(a);
  ToolRun r = irradiance(bake);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> neutral = {
      "--set", R"(materials.can.nodes.ink={"type": "tint", "input": "paint", "amount": 0})",
      "--set", "materials.lid.output=\"metal\"",
      "--set", "materials.ground.output=\"floor\""};
  for (const bool from_file : {true, false}) {
    SCOPED_TRACE(from_file ? "cache from nytr-irradiance" : "cache baked in the preparation pass");
    const json indirect = from_file ? json{{"type", "irradiance_cache"}, {"file", cache}}
                                    : json{{"type", "irradiance_cache"}, {"accuracy", 0.5}};
    const std::vector<std::string> integrator = {
        "--set", "integrator=" + json{{"type", "irrcache"}, {"indirect", indirect}}.dump()};
    const std::string f = dir_ / (from_file ? "ic-frame.exr" : "ic-frame-baked.exr");
    std::vector<std::string> args = {can_dir() + "/soda-can.json", "-q", "--spp", "4", "--set",
                                     "film.effect_channels=true",  "-o", f};
    for (const auto& a : geometry_sets()) args.push_back(a);
    args.insert(args.end(), integrator.begin(), integrator.end());
    r = render(args);
    ASSERT_EQ(r.code, 0) << r.err;
    film::ExrImage frame_img = film::read_exr(f);
    EXPECT_EQ(frame_img.attributes.at("nytr/integrator"), "irrcache");
    for (const bool neutral_effects : {false, true}) {
      std::vector<std::string> extra = integrator;
      if (neutral_effects) extra.insert(extra.end(), neutral.begin(), neutral.end());
      const std::string tag = std::string(from_file ? "f" : "b") + (neutral_effects ? "n" : "e");
      ToolRun c = cached(f, dir_ / ("ic-c" + tag + ".exr"), extra);
      ASSERT_EQ(c.code, 0) << c.err;
      ToolRun l = live(dir_ / ("ic-l" + tag + ".exr"), extra);
      ASSERT_EQ(l.code, 0) << l.err;
      EXPECT_EQ(l.err, "");
      film::ExrImage ci = film::read_exr(dir_ / ("ic-c" + tag + ".exr")),
                     li = film::read_exr(dir_ / ("ic-l" + tag + ".exr"));
      EXPECT_EQ(li.attributes.at("nytr/renderer"), "nytr-effect (path C: live)");
      EXPECT_EQ(expect_same(ci, li, 0.f), 4);
      if (neutral_effects) expect_beauty_from_breakdown(frame_img, li);
    }
  }
  // Not vacuous: the cache's indirect light is in the breakdown the effects read.
  film::EffectFrame fr = film::read_effect_frame(dir_ / "ic-frame.exr");
  double indirect = 0, total = 0;
  for (size_t i = 0; i < size_t(fr.width) * fr.height; ++i) {
    const film::EffectPixel& p = fr.pixels[i];
    for (int k = 0; k < 3; ++k) {
      indirect += film::half_to_float(p.fx[2][k]);  // fx.indirect_diffuse
      total += p.rgb[k];
    }
  }
  EXPECT_GT(indirect, 0.05 * total);
}

TEST_F(PathCLive, LiveWithPhysicalIsAUsageErrorAndTexturedEffectsAreRefused) {
  std::string f = frame();
  fs::create_directories(dir_ / "out");
  ToolRun r = live(dir_ / "out/l.exr", {"--physical", f});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--live and --physical"), std::string::npos) << r.err;
  // As in the cached path: an effect colour from a texture needs the uv, which the film has not.
  r = live(dir_ / "out/l.exr", {"--set", "materials.can.nodes.rim.color=\"label\""});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("/materials/can"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("texture-valued"), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) ADD_FAILURE() << "left behind: " << e.path();
}

// ---- bad input ---------------------------------------------------------------------------------------

class PathAErrors : public PathA {
 protected:
  json scene() {
    json s = json::parse(slurp(can_dir() + "/soda-can.json"));
    s["objects"][0]["geometry"] = dir_ / "soda-can.nyg";
    s["objects"][1]["geometry"] = dir_ / "ground.nyg";
    s["materials"]["can"]["nodes"]["label"]["file"] = can_dir() + "/label.png";
    return s;
  }
  std::string write(const json& s) {
    write_text(dir_ / "bad.json", s.dump(2));
    return dir_ / "bad.json";
  }
  // Runs with -q (no progress lines before the message) and checks the exit code, the message and
  // that nothing was written.
  void expect_error(std::vector<std::string> args, int code, const std::vector<std::string>& fragments) {
    fs::create_directories(dir_ / "out");
    args.insert(args.begin(), "-q");
    ToolRun r = effect(args);
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_EQ(r.err.rfind("nytr-effect: error: ", 0), 0u) << r.err;
    for (const auto& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << "expected '" << f << "' in: " << r.err;
    EXPECT_EQ(r.out, "");
    for (const auto& e : fs::directory_iterator(dir_ / "out")) ADD_FAILURE() << "left behind: " << e.path();
  }
  std::string out() { return dir_ / "out/out.exr"; }
};

TEST_F(PathAErrors, EffectParameterOfTheWrongType) {
  json s = scene();
  s["materials"]["can"]["nodes"]["toon"]["bands"] = json::array({1, 2});
  expect_error({write(s), "-o", out()}, 3, {"bad.json:/materials/can/nodes/toon/bands", "expected a number"});
  s["materials"]["can"]["nodes"]["toon"]["bands"] = "three";  // a string is a connection
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/toon/bands", "connects to unknown node 'three'"});
  s["materials"]["can"]["nodes"]["toon"]["softness"] = "label";  // a texture where a constant is needed
  s["materials"]["can"]["nodes"]["toon"]["bands"] = 3;
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/toon/softness", "must be a constant number"});
  s = scene();
  s["materials"]["can"]["nodes"]["toon"]["bands"] = 2.5;
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/toon/bands", "expected an integer"});
  s = scene();
  s["materials"]["can"]["nodes"]["toon"]["component"] = "warmth";
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/toon/component", "unknown component 'warmth'"});
  s = scene();
  s["materials"]["can"]["nodes"]["toon"]["input"] = "label";
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/toon/input", "'label' is a texture node"});
  // --set reaches effect parameters and is checked the same way.
  expect_error({write(scene()), "--set", "materials.can.nodes.ink.width=40", "-o", out()}, 3,
               {"/materials/can/nodes/ink/width", "outside"});
}

TEST_F(PathAErrors, UnknownNode) {
  json s = scene();
  s["materials"]["can"]["nodes"]["toon"]["type"] = "toon_shader";
  expect_error({write(s), "-o", out()}, 3,
               {"/materials/can/nodes/toon/type", "unknown node type 'toon_shader'", "toon_ramp"});
  s = scene();
  s["materials"]["can"]["nodes"]["rim"]["input"] = "tone";
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/rim/input", "unknown node 'tone'"});
}

TEST_F(PathAErrors, MissingFiles) {
  expect_error({dir_ / "nothing.json", "-o", out()}, 3, {"nothing.json"});
  json s = scene();
  s["objects"][0]["geometry"] = dir_ / "gone.nyg";
  expect_error({write(s), "-o", out()}, 3, {"/objects/0/geometry", "gone.nyg"});
  s = scene();
  s["materials"]["can"]["nodes"]["label"]["file"] = dir_ / "no-label.png";
  expect_error({write(s), "-o", out()}, 3, {"/materials/can/nodes/label/file", "no-label.png"});
}

TEST_F(PathAErrors, UsageAndOutput) {
  expect_error({write(scene())}, 2, {"no output given"});
  expect_error({write(scene()), "-o", dir_ / "out/out.png"}, 2, {"-o", "out.png", "the output must be a .exr file"});
  expect_error({write(scene()), "--spp", "0", "-o", out()}, 2, {"--spp"});
  expect_error({write(scene()), "--size", "12", "-o", out()}, 2, {"--size expects WxH"});
  expect_error({write(scene()), "-o", dir_ / "missing-dir/out.exr"}, 4, {"missing-dir"});
}

}  // namespace
}  // namespace nytr::test

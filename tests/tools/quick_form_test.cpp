// The quick form of nytr-render and nytr-effect on a user's own model (issue 15): a model without
// lights is lit by the announced default, the automatic camera frames the model from its front
// (+Z), --env and --sky light it, --set paths resolve against the current directory, and the PNG
// preview's exposure and view are recorded. Run as the real binaries.
#include <nlohmann/json.hpp>

#include "film/effect_frame.h"
#include "nytr_test.h"

namespace nytr::test {
namespace {

using json = nlohmann::json;

// Two spheres side by side, "left" at x = -1 and "right" at x = +1, each its own object.
geometry::MeshData two_spheres() {
  geometry::MeshData a = uv_sphere(-1, 0, 0, 0.6, 16, 32, lambert_tree(0.8, 0.8, 0.8));
  geometry::MeshData b = uv_sphere(1, 0, 0, 0.6, 16, 32, lambert_tree(0.8, 0.8, 0.8));
  const uint32_t base = uint32_t(a.positions.size() / 3);
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  a.uvs.insert(a.uvs.end(), b.uvs.begin(), b.uvs.end());
  for (uint32_t i : b.indices) a.indices.push_back(base + i);
  a.triangle_object.insert(a.triangle_object.end(), b.indices.size() / 3, 1);
  a.triangle_material.insert(a.triangle_material.end(), b.indices.size() / 3, 0);
  a.object_names = {"left", "right"};
  return a;
}

double mean(const std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}

// A lat-long environment of one radiance.
void write_env(const std::string& path, int w, int h, float value) {
  BigVector<float> rgba(size_t(w) * size_t(h) * 4);
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = i % 4 == 3 ? 1.f : value;
  film::write_rgba_exr(path, w, h, rgba, {});
}

class QuickForm : public ::testing::Test {
 protected:
  void SetUp() override {
    geometry::write_geometry(dir_ / "spheres.nyg", two_spheres());
    geometry::write_geometry(
        dir_ / "lamp.nyg",
        plane_y(-1, 1, -1, 1, 0, R"({"nodes": {"e": {"type": "emission", "color": 2}}, "output": "e"})"));
  }
  std::string out() const { return dir_ / "out.exr"; }
  ScratchDir dir_;
};

TEST_F(QuickForm, AModelWithoutLightsIsLitByTheAnnouncedDefault) {
  ToolRun r = render({dir_ / "spheres.nyg", "--size", "48x32", "--spp", "4", "-o", out()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("the scene has no light: lit by a neutral default"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("the image will be black"), std::string::npos) << r.err;
  film::ExrImage img = film::read_exr(out());
  // The spheres are lit: their mean brightness is that of a grey surface under light, not 0.
  const auto& R = channel(img, "R");
  const auto& id = channel(img, "IndexOB.X");
  double lit = 0;
  int n = 0;
  for (size_t i = 0; i < R.size(); ++i)
    if (id[i] < 2) {
      lit += R[i];
      ++n;
    }
  ASSERT_GT(n, 50);
  EXPECT_GT(lit / n, 0.1) << "the model renders dark";
  // Recorded in the header: the lights the default added.
  json doc = json::parse(img.attributes.at("nytr/scene_json"));
  ASSERT_EQ(doc["lights"].size(), 2u);
  EXPECT_EQ(doc["lights"][0]["name"], "default_environment");
  EXPECT_EQ(doc["lights"][1]["name"], "default_key");
  // -q: announced, but quietly.
  r = render({dir_ / "spheres.nyg", "--size", "8x8", "--spp", "1", "-o", out(), "-q"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.err, "");
}

TEST_F(QuickForm, AnEmissiveModelKeepsItsOwnLight) {
  ToolRun r = render({dir_ / "lamp.nyg", "--size", "8x8", "--spp", "1", "-o", out()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("no light"), std::string::npos) << r.err;
  json doc = json::parse(film::read_exr(out()).attributes.at("nytr/scene_json"));
  EXPECT_FALSE(doc.contains("lights"));
}

TEST_F(QuickForm, TheAutomaticCameraFramesTheModelFromPlusZ) {
  ToolRun r = render({dir_ / "spheres.nyg", "--size", "64x32", "--spp", "1", "-o", out(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage img = film::read_exr(out());
  json doc = json::parse(img.attributes.at("nytr/scene_json"));
  EXPECT_GT(doc["camera"]["position"][2].get<double>(), 0.6) << doc["camera"].dump();
  // Seen from +Z with +Y up, +X is to the right: "right" fills the right half, "left" the left one.
  json names = json::parse(img.attributes.at("nytr/object_names"));
  const auto& id = channel(img, "IndexOB.X");
  int left_px = 0, right_px = 0, misplaced = 0, on_border = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float o = id[size_t(y * img.width + x)];
      if (o >= 2) continue;
      const std::string name = names[size_t(o)];
      (name == "left" ? left_px : right_px)++;
      if ((name == "right") != (x >= img.width / 2)) ++misplaced;
      if (x == 0 || y == 0 || x == img.width - 1 || y == img.height - 1) ++on_border;
    }
  EXPECT_GT(left_px, 40);
  EXPECT_GT(right_px, 40);
  EXPECT_EQ(misplaced, 0) << "the model is seen mirrored (from -Z)";
  EXPECT_EQ(on_border, 0) << "the model is cut by the frame";
  // A portrait image frames the same model in its narrower width.
  r = render({dir_ / "spheres.nyg", "--size", "24x48", "--spp", "1", "-o", out(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  img = film::read_exr(out());
  const auto& id2 = channel(img, "IndexOB.X");
  for (int y = 0; y < img.height; ++y)
    for (int x : {0, img.width - 1}) EXPECT_GE(id2[size_t(y * img.width + x)], 2.f) << "cut at x " << x;
}

TEST_F(QuickForm, EnvLightsTheModelWithAnImage) {
  write_env(dir_ / "studio.exr", 16, 8, 0.75f);
  ToolRun r =
      render({dir_ / "spheres.nyg", "--env", dir_ / "studio.exr", "--size", "32x16", "--spp", "2", "-o", out()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("no light"), std::string::npos) << r.err;
  film::ExrImage img = film::read_exr(out());
  // The corner pixels see the environment itself.
  EXPECT_NEAR(channel(img, "R")[0], 0.75f, 1e-5f);
  json doc = json::parse(img.attributes.at("nytr/scene_json"));
  ASSERT_EQ(doc["lights"].size(), 1u);
  EXPECT_EQ(doc["lights"][0]["type"], "environment");
  // Not an image: a usage error before anything is rendered.
  write_text(dir_ / "studio.png", "x");
  r = render({dir_ / "spheres.nyg", "--env", dir_ / "studio.png", "-o", out(), "-q"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--env takes a lat-long environment image (.exr or .hdr)"), std::string::npos) << r.err;
}

TEST_F(QuickForm, SkyLightsTheModelWithDaylight) {
  ToolRun r = render({dir_ / "spheres.nyg", "--sky", "--size", "16x8", "--spp", "2", "-o", out()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("no light"), std::string::npos) << r.err;
  film::ExrImage img = film::read_exr(out());
  json doc = json::parse(img.attributes.at("nytr/scene_json"));
  ASSERT_EQ(doc["lights"].size(), 1u);
  EXPECT_EQ(doc["lights"][0]["type"], "sky");
  // Daylight on the top pixel row: blue-ish sky.
  const auto& B = channel(img, "B");
  const auto& R = channel(img, "R");
  EXPECT_GT(B[0], R[0]);
  EXPECT_GT(mean(B), 0.01);
}

TEST_F(QuickForm, SetPathsResolveAgainstTheCurrentDirectory) {
  fs::create_directory(dir_ / "work");
  write_env(dir_ / "work/here.exr", 8, 4, 0.5f);
  // Run from dir/work with the model elsewhere: "here.exr" is the user's, in the current directory.
  ScratchDir io;
  std::string cmd = "cd " + shell_quote(dir_ / "work") + " && " + shell_quote(NYTR_RENDER_BIN) + " " +
                    shell_quote(dir_ / "spheres.nyg") +
                    " --set 'lights=[{\"type\": \"environment\", \"file\": \"here.exr\"}]' --size 8x8 --spp 1 -q -o " +
                    shell_quote(out()) + " 2>" + shell_quote(io / "err");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(io / "err");
  EXPECT_NEAR(channel(film::read_exr(out()), "R")[0], 0.5f, 1e-5f);
}

TEST_F(QuickForm, PreviewExposureAndViewAreRecorded) {
  ToolRun r = render({dir_ / "spheres.nyg", "--size", "8x8", "--spp", "1", "--exposure", "1.5", "--view", "filmic",
                      "-o", out(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(film::read_exr(out()).attributes.at("nytr/preview"), "filmic, exposure 1.5 EV");
  EXPECT_TRUE(fs::exists(dir_ / "out.png"));
  r = render({dir_ / "spheres.nyg", "--view", "agx", "-o", out(), "-q"});
  EXPECT_EQ(r.code, 2) << r.err;
}

TEST_F(QuickForm, EffectQuickFormIsLitToo) {
  ToolRun r = run_tool(NYTR_EFFECT_BIN, {dir_ / "spheres.nyg", "--size", "48x32", "--spp", "1", "-o", out()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("the scene has no light: lit by a neutral default"), std::string::npos) << r.err;
  film::ExrImage img = film::read_exr(out());
  const auto& R = channel(img, "R");
  const auto& id = channel(img, "IndexOB.X");
  double lit = 0;
  int n = 0;
  for (size_t i = 0; i < R.size(); ++i)
    if (id[i] < 2) {
      lit += R[i];
      ++n;
    }
  ASSERT_GT(n, 50);
  EXPECT_GT(lit / n, 0.1) << "path A renders the model dark";
}

}  // namespace
}  // namespace nytr::test

// nytr-render on bad input, run as the real binary (DESIGN.md §7, formats/scene/SPEC.md): each case
// checks the exit code, that the message names the file and the place (line/column, JSON path or
// byte offset) and says what was wrong, and that NO output is left behind — neither out.exr nor
// out.png nor a temporary (.out.tmp*) file. A good run with -q has a clean stderr and stdout.
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "nytr_test.h"

namespace nytr::test {
namespace {

using json = nlohmann::json;

// A tiny valid scene: a lambert quad under a point light, seen from above.
json base_scene() {
  return json::parse(R"({
    "camera": {"position": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
    "film": {"width": 8, "height": 8, "spp": 2},
    "lights": [{"name": "key", "type": "point", "position": [0, 1, 0], "intensity": 1}],
    "objects": [{"geometry": "plane.nyg"}]
  })");
}

class RenderErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    geometry::write_geometry(dir_ / "plane.nyg", plane_y(-1, 1, -1, 1, 0, lambert_tree(0.5, 0.5, 0.5)));
    fs::create_directory(out_dir());
  }
  std::string out_dir() const { return dir_ / "out"; }
  // Between the cases of one test: a failed case must not spoil the next one's check.
  void clear_out() {
    fs::remove_all(out_dir());
    fs::create_directory(out_dir());
  }
  std::string out() const { return out_dir() + "/out.exr"; }
  std::string scene_path() const { return dir_ / "scene.json"; }
  std::string write_scene(const json& j) {
    write_text(scene_path(), j.dump(2));
    return scene_path();
  }
  // Nothing in the output directory, nothing new beside the inputs.
  void expect_no_output(const std::set<std::string>& inputs = {"plane.nyg", "scene.json", "out"}) {
    for (const auto& e : fs::directory_iterator(out_dir())) ADD_FAILURE() << "left behind: " << e.path();
    for (const auto& e : fs::directory_iterator(dir_.path()))
      EXPECT_TRUE(inputs.count(e.path().filename().string())) << "left behind: " << e.path();
  }
  // Runs and checks the exit code, the "nytr-render: error: " prefix, the given fragments of the
  // message, an empty stdout, and that nothing was written.
  ToolRun expect_error(const std::vector<std::string>& args, int code, const std::vector<std::string>& fragments,
                       const std::set<std::string>& inputs = {"plane.nyg", "scene.json", "out"}) {
    ToolRun r = render(args);
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_EQ(r.err.rfind("nytr-render: error: ", 0), 0u) << "stderr: " << r.err;
    for (const auto& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << "expected '" << f << "' in: " << r.err;
    EXPECT_EQ(r.out, "") << "stdout must stay clean";
    expect_no_output(inputs);
    return r;
  }

  ScratchDir dir_;
};

// ---- JSON syntax ----

TEST_F(RenderErrors, TruncatedJsonNamesLineAndColumn) {
  write_text(scene_path(), "{\n  \"camera\": {\"position\": [1, 2");
  ToolRun r = expect_error({scene_path(), "-o", out(), "-q"}, 3, {scene_path() + ":line 2, column ", "invalid JSON"});
  EXPECT_TRUE(std::regex_search(r.err, std::regex(":line 2, column [0-9]+: "))) << r.err;
}

TEST_F(RenderErrors, GarbageJsonNamesLineAndColumn) {
  write_text(scene_path(), "{\n  \"camera\": {},\n  \"film\": {\"width\": 8,, }\n}\n");
  ToolRun r = expect_error({scene_path(), "-o", out(), "-q"}, 3, {scene_path() + ":line 3, column ", "invalid JSON"});
  // The column of the second comma (1-based).
  EXPECT_NE(r.err.find(":line 3, column 23: "), std::string::npos) << r.err;
}

TEST_F(RenderErrors, BinaryGarbageAsSceneIsAnInputError) {
  write_text(scene_path(), std::string("\x89PNG\r\n\x1a\n\0\0\0", 11));
  expect_error({scene_path(), "-o", out(), "-q"}, 3, {scene_path() + ":line 1, column "});
}

TEST_F(RenderErrors, SceneThatIsNotAnObject) {
  write_text(scene_path(), "[1, 2, 3]");
  expect_error({scene_path(), "-o", out(), "-q"}, 3, {scene_path() + ":/: "});
}

// ---- values ----

TEST_F(RenderErrors, WrongTypeNamesTheJsonPath) {
  json s = base_scene();
  s["film"]["spp"] = "many";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/film/spp: ", "expected an integer", "many"});
}

TEST_F(RenderErrors, WrongTypeInAnArrayNamesTheIndex) {
  json s = base_scene();
  s["lights"][0]["position"] = {0, "up", 0};
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/lights/0/position"});
}

TEST_F(RenderErrors, WrongTypeThroughSet) {
  expect_error({write_scene(base_scene()), "-o", out(), "-q", "--set", "film.width=[1,2]"}, 3,
               {scene_path() + ":/film/width: ", "expected an integer"});
}

TEST_F(RenderErrors, UnknownKeyIsAWarningNamingIt) {
  json s = base_scene();
  s["film"]["bogus_key"] = 1;
  s["lights"][0]["colour"] = json::array({1, 1, 1});
  ToolRun r = render({write_scene(s), "-o", out()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(scene_path() + ":/film/bogus_key: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'bogus_key'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(scene_path() + ":/lights/0/colour: "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::exists(out()));
}

TEST_F(RenderErrors, NaNThroughSetIsRejected) {
  expect_error({write_scene(base_scene()), "-o", out(), "-q", "--set", "camera.fov=nan"}, 3,
               {scene_path() + ":/camera/fov: "});
}

TEST_F(RenderErrors, HugeFovIsRejected) {
  json s = base_scene();
  s["camera"]["fov"] = 1e30;
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/camera/fov: ", "outside"});
}

TEST_F(RenderErrors, NegativeSppIsRejected) {
  json s = base_scene();
  s["film"]["spp"] = -3;
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/film/spp: ", "outside"});
}

// Finite as JSON (double) but not as float: a value beyond FLT_MAX would become inf inside the
// renderer (a light at infinity, an infinite intensity, a camera at infinity) and must be refused
// at the JSON path like any other non-finite number.
TEST_F(RenderErrors, NumbersBeyondFloatRangeAreRejected) {
  struct Case {
    const char* set;
    const char* where;
  };
  for (const Case& c : {Case{"lights.0.position=[0,1e300,0]", "/lights/0/position"},
                        Case{"lights.0.intensity=1e39", "/lights/0/intensity"},
                        Case{"objects.0.transform=[{\"translate\":[1e300,0,0]}]", "/objects/0/transform"},
                        Case{"camera.position=[0,3,-1e39]", "/camera/position"}}) {
    SCOPED_TRACE(c.set);
    expect_error({write_scene(base_scene()), "-o", out(), "-q", "--set", c.set}, 3, {scene_path() + ":" + c.where});
    clear_out();
  }
}

TEST_F(RenderErrors, MissingCamera) {
  json s = base_scene();
  s.erase("camera");
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/camera: "});
}

// ---- shade trees ----

TEST_F(RenderErrors, UnknownNodeTypeListsTheValidOnes) {
  json s = base_scene();
  s["materials"] = {{"m", {{"nodes", {{"a", {{"type", "lamber"}, {"color", 0.5}}}}}, {"output", "a"}}}};
  s["objects"][0]["material"] = "m";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3,
               {scene_path() + ":/materials/m/nodes/a/type: ", "'lamber'", "lambert", "phong", "mirror", "dielectric",
                "emission", "image_texture"});
}

TEST_F(RenderErrors, CycleInAShadeTreeNamesTheNodes) {
  json s = base_scene();
  s["materials"] = json::parse(R"({"m": {"nodes": {
      "a": {"type": "mix", "a": "b", "b": "c", "factor": 0.5},
      "b": {"type": "add", "a": "a", "b": "c"},
      "c": {"type": "lambert", "color": 0.5}}, "output": "a"}})");
  s["objects"][0]["material"] = "m";
  ToolRun r = expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/materials/m/nodes/", "cycle"});
  EXPECT_TRUE(std::regex_search(r.err, std::regex("a -> b -> a|b -> a -> b"))) << r.err;
}

TEST_F(RenderErrors, ConnectionToAnUnknownNode) {
  json s = base_scene();
  s["materials"] = json::parse(R"({"m": {"nodes": {"c": {"type": "lambert", "color": "nowhere"}}, "output": "c"}})");
  s["objects"][0]["material"] = "m";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/materials/m/nodes/c/color", "nowhere"});
}

TEST_F(RenderErrors, UnknownMaterialOfAnObject) {
  json s = base_scene();
  s["objects"][0]["material"] = "gold";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/objects/0/material: ", "gold"});
}

TEST_F(RenderErrors, MissingTextureFile) {
  json s = base_scene();
  s["materials"] = json::parse(R"({"m": {"nodes": {
      "t": {"type": "image_texture", "file": "nothere.png"},
      "c": {"type": "lambert", "color": "t"}}, "output": "c"}})");
  s["objects"][0]["material"] = "m";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/materials/m/nodes/t/file: ", "nothere.png"});
}

// ---- lights ----

TEST_F(RenderErrors, UnknownLightType) {
  json s = base_scene();
  s["lights"][0] = {{"type", "area_light"}, {"position", {0, 1, 0}}};
  expect_error({write_scene(s), "-o", out(), "-q"}, 3,
               {scene_path() + ":/lights/0/type: ", "'area_light'", "point", "spot", "directional", "environment"});
}

TEST_F(RenderErrors, TwoEnvironmentLights) {
  json s = base_scene();
  s["lights"] = json::parse(R"([{"type": "environment", "radiance": 1}, {"type": "environment", "radiance": 2}])");
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/lights/1"});
}

// ---- geometry ----

TEST_F(RenderErrors, MissingGeometryFileIsNamed) {
  json s = base_scene();
  s["objects"][0]["geometry"] = "nothere.nyg";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {"nothere.nyg", "No such file"});
}

// The error names the scene file and the JSON path that refers to the missing file (DESIGN.md §7:
// errors name the file and the location), not only the missing file itself.
TEST_F(RenderErrors, MissingGeometryFileNamesTheSceneLocation) {
  json s = base_scene();
  s["objects"][0]["geometry"] = "nothere.nyg";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/objects/0/geometry: ", "nothere.nyg"});
}

TEST_F(RenderErrors, GarbageGeometryFile) {
  std::string junk(3000, '\0');
  for (size_t i = 0; i < junk.size(); ++i) junk[i] = char((i * 2654435761u) >> 13);
  write_text(dir_ / "garbage.nyg", junk);
  json s = base_scene();
  s["objects"][0]["geometry"] = "garbage.nyg";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {"garbage.nyg:byte 0: ", "not a .nyg file"},
               {"plane.nyg", "scene.json", "out", "garbage.nyg"});
}

TEST_F(RenderErrors, TruncatedGeometryFile) {
  std::string bytes = slurp(dir_ / "plane.nyg");
  ASSERT_GT(bytes.size(), 200u);
  write_text(dir_ / "trunc.nyg", bytes.substr(0, bytes.size() / 2));
  json s = base_scene();
  s["objects"][0]["geometry"] = "trunc.nyg";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {"trunc.nyg:byte ", "truncated"},
               {"plane.nyg", "scene.json", "out", "trunc.nyg"});
}

TEST_F(RenderErrors, TruncatedGeometryFileInTheQuickForm) {
  std::string bytes = slurp(dir_ / "plane.nyg");
  write_text(dir_ / "trunc.nyg", bytes.substr(0, 100));
  expect_error({dir_ / "trunc.nyg", "-o", out(), "-q", "--size", "8x8", "--spp", "1"}, 3, {"trunc.nyg:byte "},
               {"plane.nyg", "out", "trunc.nyg"});
}

TEST_F(RenderErrors, GeometryThatIsNotNyg) {
  write_text(dir_ / "mesh.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  json s = base_scene();
  s["objects"][0]["geometry"] = "mesh.obj";
  expect_error({write_scene(s), "-o", out(), "-q"}, 3, {scene_path() + ":/objects/0/geometry: ", "nytr-mesh"},
               {"plane.nyg", "scene.json", "out", "mesh.obj"});
}

// ---- outputs ----

TEST_F(RenderErrors, OutputDirectoryMissing) {
  expect_error({write_scene(base_scene()), "-o", dir_ / "no/such/dir/out.exr", "-q"}, 4,
               {dir_ / "no/such/dir/out.exr"});
}

TEST_F(RenderErrors, OutputDirectoryIsAFile) {
  write_text(dir_ / "afile", "x");
  expect_error({write_scene(base_scene()), "-o", dir_ / "afile/out.exr", "-q"}, 4, {dir_ / "afile/out.exr"},
               {"plane.nyg", "scene.json", "out", "afile"});
}

TEST_F(RenderErrors, OutputIsADirectory) {
  fs::create_directory(out());
  ToolRun r = render({write_scene(base_scene()), "-o", out(), "-q"});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("nytr-render: error: " + out()), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(out_dir()))
    EXPECT_EQ(e.path().filename(), "out.exr") << "left behind: " << e.path();
}

TEST_F(RenderErrors, OutputDirectoryNotWritable) {
  // /proc refuses new files whoever asks (a chmod'ed directory would not stop root).
  expect_error({write_scene(base_scene()), "-o", "/proc/out.exr", "-q"}, 4, {"/proc/out.exr", "cannot create a file"});
}

// ---- usage ----

TEST_F(RenderErrors, NoOutputIsAUsageError) { expect_error({write_scene(base_scene()), "-q"}, 2, {"-o"}); }

TEST_F(RenderErrors, NoInputIsAUsageError) { expect_error({"-o", out(), "-q"}, 2, {"input"}); }

TEST_F(RenderErrors, BadSizeIsAUsageError) {
  for (const char* size : {"0x5", "abc", "64", "64x64x3"}) {
    SCOPED_TRACE(size);
    expect_error({write_scene(base_scene()), "-o", out(), "--size", size, "-q"}, 2, {"--size", size});
    clear_out();
  }
}

TEST_F(RenderErrors, OutputMustBeExr) {
  expect_error({write_scene(base_scene()), "-o", out_dir() + "/out.png", "-q"}, 2, {"out.png"});
}

TEST_F(RenderErrors, InputOfUnknownKind) {
  write_text(dir_ / "scene.yaml", "camera: {}\n");
  expect_error({dir_ / "scene.yaml", "-o", out(), "-q"}, 2, {"scene.yaml"}, {"plane.nyg", "out", "scene.yaml"});
}

TEST_F(RenderErrors, BadSetIsAUsageError) {
  expect_error({write_scene(base_scene()), "-o", out(), "-q", "--set", "no-equals-sign"}, 2, {"--set"});
}

// CLI11's own parse errors (a bad number, an unknown flag) go through the same "tool: error:"
// channel as every other error (STYLE.md, "Tools"), still exit 2, and write nothing.
TEST_F(RenderErrors, ParserErrorsAreUsageErrors) {
  for (std::vector<std::string> extra :
       {std::vector<std::string>{"--spp", "0"}, {"--spp", "ten"}, {"--bogus-flag"}, {"--tile-size", "3"}}) {
    std::vector<std::string> args = {write_scene(base_scene()), "-o", out(), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    SCOPED_TRACE(extra[0]);
    ToolRun r = render(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
    expect_no_output();
    clear_out();
  }
}

TEST_F(RenderErrors, ParserErrorsUseTheToolErrorPrefix) {
  for (std::vector<std::string> extra : {std::vector<std::string>{"--spp", "0"}, {"--bogus-flag"}}) {
    std::vector<std::string> args = {write_scene(base_scene()), "-o", out(), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    SCOPED_TRACE(extra[0]);
    ToolRun r = render(args);
    EXPECT_EQ(r.err.rfind("nytr-render: error: ", 0), 0u) << "stderr: " << r.err;
  }
}

// ---- a good run ----

TEST_F(RenderErrors, GoodRunIsQuiet) {
  ToolRun r = render({write_scene(base_scene()), "-o", out(), "-q"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(out_dir())) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"out.exr", "out.png"}));
  film::ExrImage img = film::read_exr(out());
  EXPECT_EQ(img.width, 8);
  EXPECT_EQ(img.height, 8);
}

TEST_F(RenderErrors, GoodQuickFormRunIsQuiet) {
  ToolRun r = render({dir_ / "plane.nyg", "--camera-pos", "0,3,0", "--camera-look", "0,0,0", "--camera-up", "0,0,-1",
                      "--fov", "60", "--size", "8x8", "--spp", "2", "-o", out(), "-q", "--no-preview"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(out_dir())) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"out.exr"}));
}

}  // namespace
}  // namespace nytr::test

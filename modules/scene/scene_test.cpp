#include "scene/scene.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/params.h"

using namespace nytr;
using namespace nytr::scene;
using json = nlohmann::json;

namespace {
const char* kScene = R"({
  "camera": {"position": [0, 1, 5], "look_at": [0, 1, 0], "fov": 45},
  "film": {"width": 64, "height": 32, "spp": 16},
  "lights": [{"name": "key", "type": "point", "position": [1, 2, 3], "intensity": [10, 10, 10]},
             {"type": "directional", "direction": [0, -1, 0], "irradiance": 2, "angular_diameter": 0.53},
             {"type": "environment", "radiance": 0.5}],
  "objects": [{"geometry": "box.nyg", "transform": [{"scale": 2}, {"translate": [1, 0, 0]}], "material": "red"}],
  "materials": {"red": {"nodes": {"d": {"type": "lambert", "color": [0.8, 0.1, 0.1]}}, "output": "d"}},
  "light_groups": {"keys": ["key"]}
})";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    json doc = parse_json_text(text, "s.json");
    for (const auto& s : sets) apply_override(doc, s);
    parse_scene(doc, "s.json", "/base");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scene, ParsesEveryPart) {
  SceneDesc s = parse_scene(json::parse(kScene), "s.json", "/base");
  EXPECT_EQ(s.film.width, 64);
  EXPECT_FLOAT_EQ(s.camera.fov, 45.f);
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].name, "key");
  EXPECT_NEAR(s.lights[1].angular_diameter, 0.53f, 1e-6f);
  EXPECT_EQ(s.objects[0].geometry, "/base/box.nyg");
  Vec4 p = s.objects[0].transform * Vec4(1, 1, 1, 1);
  EXPECT_FLOAT_EQ(p.x, 3.f);  // scale then translate
  EXPECT_FLOAT_EQ(p.y, 2.f);
  EXPECT_EQ(s.materials.count("red"), 1u);
  ASSERT_EQ(s.light_groups.size(), 1u);
  EXPECT_EQ(s.light_groups[0].second[0], "key");
  EXPECT_EQ(s.integrator.type, "pt");
  EXPECT_EQ(s.source_hash.size(), 16u);
}

TEST(Scene, OverridesApplyBeforeParsing) {
  json doc = json::parse(kScene);
  apply_override(doc, "film.spp=4");
  apply_override(doc, "lights.0.intensity=[1,2,3]");
  apply_override(doc, "integrator.type=pt");
  SceneDesc s = parse_scene(doc, "s.json", ".");
  EXPECT_EQ(s.film.spp, 4);
  EXPECT_FLOAT_EQ(s.lights[0].intensity.b, 3.f);
  EXPECT_THROW(apply_override(doc, "nokey"), UsageError);
  EXPECT_THROW(apply_override(doc, "lights.9.x=1"), UsageError);
}

TEST(Scene, WrongTypesNameTheJsonPath) {
  EXPECT_NE(error_of(kScene, {"film.spp=\"many\""}).find("s.json:/film/spp: expected an integer"), std::string::npos);
  EXPECT_NE(error_of(kScene, {"camera.position=[1,2]"}).find("/camera/position"), std::string::npos);
  EXPECT_NE(error_of(kScene, {"lights.0.type=laser"}).find("/lights/0/type: unknown light type 'laser'"),
            std::string::npos);
  EXPECT_NE(error_of(kScene, {"objects.0.material=blue"}).find("unknown material 'blue'"), std::string::npos);
  EXPECT_NE(error_of(kScene, {"camera.up=[0,0,-1]"}).find("parallel"), std::string::npos);
  EXPECT_NE(error_of(kScene, {"camera.type=orthographic"}).find("s.json:/camera/height: missing required number"),
            std::string::npos);
  EXPECT_NE(error_of(kScene, {"camera.type=fisheye"}).find("valid: perspective, orthographic"), std::string::npos);
  EXPECT_EQ(error_of(kScene, {"camera.type=orthographic", "camera.height=10"}), "");
  EXPECT_NE(error_of(kScene, {"film.width=0"}).find("outside"), std::string::npos);
  EXPECT_NE(error_of(kScene, {"objects.0.transform=[{\"shear\": 1}]"}).find("unknown transform step"),
            std::string::npos);
  EXPECT_NE(error_of("{\"camera\": [1,\n 2,, ]}").find("s.json:line 2, column 4"), std::string::npos)
      << error_of("{\"camera\": [1,\n 2,, ]}");
}

TEST(Scene, UnknownKeysWarn) {
  int before = log::warning_count();
  json doc = json::parse(kScene);
  doc["flim"] = 1;
  doc["camera"]["zoom"] = 2;
  parse_scene(doc, "s.json", ".");
  EXPECT_EQ(log::warning_count(), before + 2);
}

TEST(Scene, UnknownKeyWarnsOnceWithASuggestion) {
  json doc = json::parse(kScene);
  doc["camera"]["look_att"] = json::array({0, 0, 0});
  doc["camera"]["look_at"] = json::array({0, 0, -1});
  doc["lihgts"] = json::array();
  int before = log::warning_count();
  testing::internal::CaptureStderr();
  parse_scene(doc, "typo.json", ".");
  parse_scene(doc, "typo.json", ".");  // the tools parse a document more than once
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(log::warning_count(), before + 2) << err;
  EXPECT_NE(err.find("typo.json:/camera/look_att: unknown key 'look_att' ignored (did you mean 'look_at'?)"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("/lihgts: unknown key 'lihgts' ignored (did you mean 'lights'?)"), std::string::npos) << err;
}

TEST(Params, ClosestKey) {
  const std::set<std::string> keys = {"film", "camera", "lights", "objects", "materials"};
  EXPECT_EQ(closest_key("flim", keys), "film");
  EXPECT_EQ(closest_key("Camera", keys), "camera");
  EXPECT_EQ(closest_key("material", keys), "materials");
  EXPECT_EQ(closest_key("zoom", keys), "");
  EXPECT_EQ(closest_key("x", keys), "");
}

TEST(Params, TypedGetters) {
  json j = json::parse(R"({"a": 1.5, "b": [1, 2, 3], "c": "x", "d": true, "n": 3})");
  Params p(j, "f", "/p");
  EXPECT_FLOAT_EQ(p.get_float("a"), 1.5f);
  EXPECT_FLOAT_EQ(p.get_vec3("b").z, 3.f);
  EXPECT_EQ(p.get_string("c"), "x");
  EXPECT_TRUE(p.get_bool("d"));
  EXPECT_EQ(p.get_int("n", std::nullopt, 0, 5), 3);
  EXPECT_FLOAT_EQ(p.get_float("missing", 7.f), 7.f);
  EXPECT_THROW(p.get_float("c"), InputError);
  EXPECT_THROW(p.get_int("a"), InputError);
  EXPECT_THROW(p.get_float("zz"), InputError);
  EXPECT_THROW(p.get_color("b", std::nullopt).r == 0 ? throw InputError("", "", "") : p.get_color("c"), InputError);
}

namespace {
std::string sky_scene(const std::string& light) {
  return R"({"camera": {"position": [0, 1, 5], "look_at": [0, 1, 0]}, "objects": [{"geometry": "box.nyg"}], "lights": [)" +
         light + "]}";
}
}  // namespace

TEST(Scene, SkyLights) {
  SceneDesc s = parse_scene(json::parse(sky_scene(R"({"name": "day", "type": "sky", "turbidity": 4,
      "sun": {"azimuth": 135, "elevation": 30}, "up": [0, 0, 1], "ground_albedo": 0.2, "scale": 0.5,
      "sun_scale": 2, "resolution": 256})")),
                            "s.json", "/base");
  ASSERT_EQ(s.lights.size(), 1u);
  const LightDesc& l = s.lights[0];
  EXPECT_EQ(l.type, "sky");
  EXPECT_FLOAT_EQ(l.turbidity, 4.f);
  EXPECT_FALSE(l.sun.from_time);
  EXPECT_DOUBLE_EQ(l.sun.azimuth, 135.0);
  EXPECT_DOUBLE_EQ(l.sun.elevation, 30.0);
  EXPECT_EQ(l.up, Vec3(0, 0, 1));
  EXPECT_EQ(l.north, Vec3(0, 1, 0));  // z-up default: +Y north (the .nyh frame)
  EXPECT_EQ(l.ground_albedo, Color(0.2f));
  EXPECT_FLOAT_EQ(l.scale, 0.5f);
  EXPECT_FLOAT_EQ(l.sun_scale, 2.f);
  EXPECT_EQ(l.resolution, 256);
  // Defaults: +Y up, north -Z, turbidity 3, black ground; the sun from a place and a time.
  s = parse_scene(json::parse(sky_scene(R"({"type": "sky", "sun": {"latitude": 39.742476, "longitude": -105.1786,
      "date": "2003-10-17", "time": "12:30:30", "utc_offset": -7}})")),
                  "s.json", "/base");
  const LightDesc& t = s.lights[0];
  EXPECT_EQ(t.name, "sky0");
  EXPECT_EQ(t.up, Vec3(0, 1, 0));
  EXPECT_EQ(t.north, Vec3(0, 0, -1));
  EXPECT_FLOAT_EQ(t.turbidity, 3.f);
  EXPECT_EQ(t.ground_albedo, Color(0.f));
  EXPECT_TRUE(t.sun.from_time);
  EXPECT_NEAR(t.sun.latitude, 39.742476, 1e-5);
  EXPECT_EQ(t.sun.year, 2003);
  EXPECT_EQ(t.sun.month, 10);
  EXPECT_EQ(t.sun.day, 17);
  EXPECT_EQ(t.sun.hour, 12);
  EXPECT_EQ(t.sun.minute, 30);
  EXPECT_DOUBLE_EQ(t.sun.second, 30.0);
  EXPECT_DOUBLE_EQ(t.sun.utc_offset, -7.0);
  s = parse_scene(json::parse(sky_scene(R"({"type": "sky", "sun": {"latitude": 0, "longitude": 0, "date": "2024-02-29",
      "time": "06:05"}})")),
                  "s.json", "/base");
  EXPECT_EQ(s.lights[0].sun.minute, 5);
  EXPECT_DOUBLE_EQ(s.lights[0].sun.second, 0.0);
  EXPECT_DOUBLE_EQ(s.lights[0].sun.utc_offset, 0.0);
}

TEST(Scene, SkyErrorsNameThePlace) {
  auto err = [](const std::string& light) { return error_of(sky_scene(light)); };
  EXPECT_NE(err(R"({"type": "sky"})").find("/lights/0/sun"), std::string::npos) << err(R"({"type": "sky"})");
  EXPECT_NE(
      err(R"({"type": "sky", "turbidity": 12, "sun": {"azimuth": 0, "elevation": 10}})").find("/lights/0/turbidity"),
      std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "sun": {"azimuth": 0}})").find("/lights/0/sun/elevation"), std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "sun": {"azimuth": 0, "elevation": 10, "date": "2020-01-01"}})").find("not both"),
            std::string::npos);
  const std::string bad_date =
      err(R"({"type": "sky", "sun": {"latitude": 0, "longitude": 0, "date": "2023-02-29", "time": "12:00"}})");
  EXPECT_NE(bad_date.find("/lights/0/sun/date: no such date"), std::string::npos) << bad_date;
  EXPECT_NE(err(R"({"type": "sky", "sun": {"latitude": 0, "longitude": 0, "date": "17.10.2003", "time": "12:00"}})")
                .find("expected a date \"YYYY-MM-DD\""),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "sun": {"latitude": 0, "longitude": 0, "date": "2003-10-17", "time": "25:00"}})")
                .find("/lights/0/sun/time: no such time"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "sun": {"latitude": 0, "longitude": 0, "date": "2003-10-17", "time": "noon"}})")
                .find("expected a time"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "sun": {"latitude": 91, "longitude": 0, "date": "2003-10-17", "time": "12:00"}})")
                .find("/lights/0/sun/latitude"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "sun": {"latitude": 0, "longitude": 0, "date": "1700-10-17", "time": "12:00"}})")
                .find("1800 to 2100"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "up": [1, 0, 0], "sun": {"azimuth": 0, "elevation": 10}})").find("/lights/0/north"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "up": [0, 0, 1], "north": [0, 0, 2], "sun": {"azimuth": 0, "elevation": 10}})")
                .find("parallel"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "ground_albedo": 1.5, "sun": {"azimuth": 0, "elevation": 10}})").find("at most 1"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "sky", "resolution": 101, "sun": {"azimuth": 0, "elevation": 10}})").find("even"),
            std::string::npos);
  EXPECT_NE(err(R"({"type": "cloud"})").find("sky)"), std::string::npos);  // the list of valid types names it
}

#include <filesystem>
#include <fstream>

#include "scene/source.h"

TEST(SceneSource, AppliesTheCommandLineSettingsLast) {
  const std::string dir = (std::filesystem::temp_directory_path() / "nytr-scene-source-test").string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/s.json";
  std::ofstream(file) << kScene;
  SourceOptions o;
  o.input = file;
  o.size = "20x10";
  o.spp = 3;
  o.seed = 9;
  o.camera_pos = Vec3(1, 2, 3);
  o.fov = 30.f;
  o.integrator = "pt";
  o.sets = {"film.spp=5"};
  SceneSource src = scene_source(o);
  EXPECT_EQ(src.file, file);
  EXPECT_EQ(src.base_dir, dir);
  json doc = json::parse(src.document_json);
  EXPECT_EQ(doc["film"]["width"], 20);
  EXPECT_EQ(doc["film"]["height"], 10);
  EXPECT_EQ(doc["film"]["spp"], 5);  // --set after --spp
  EXPECT_EQ(doc["seed"], 9);
  EXPECT_EQ(doc["camera"]["position"], json::array({1.f, 2.f, 3.f}));
  EXPECT_EQ(doc["camera"]["look_at"], json::array({0, 1, 0}));  // the file's
  EXPECT_EQ(doc["camera"]["fov"], 30.f);
  EXPECT_EQ(doc["integrator"]["type"], "pt");

  o.size = "20by10";
  EXPECT_THROW(scene_source(o), UsageError);
  o.size.reset();
  o.input = dir + "/s.obj";
  EXPECT_THROW(scene_source(o), UsageError);
  std::ofstream(dir + "/list.json") << "[1, 2]";
  o.input = dir + "/list.json";
  EXPECT_THROW(scene_source(o), InputError);
  std::filesystem::remove_all(dir);
}

// scene/scene.h — the scene file (formats/scene/SPEC.md) parsed into plain descriptions.
//
// Nothing here opens geometry or images: the render module turns a SceneDesc into the runtime
// scene. Relative file names are resolved against the scene file's directory.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::scene {

struct CameraDesc {
  std::string type = "perspective";
  Vec3 position{0.f, 0.f, 0.f}, look_at{0.f, 0.f, -1.f}, up{0.f, 1.f, 0.f};
  float fov = 40.f;          // perspective: vertical field of view, degrees
  float ortho_height = 1.f;  // orthographic: height of the view in scene units (map views)
};

struct FilmDesc {
  int width = 640, height = 480, spp = 64;
  bool effect_channels = false;  // write the fx.* light breakdown (path C's cached input)
};

// The pixel filter (formats/scene/SPEC.md, "integrator"), applied by filter importance sampling.
struct FilterDesc {
  std::string type = "box";  // box | triangle | gaussian | mitchell | blackman_harris
  float radius = 0.5f;       // pixels; box 0.5 is one pixel wide (each sample in its own pixel)
};

// The settings every integrator shares. Each integrator reads its own keys of the same JSON object
// (`integrator` of the document) through Params when it is configured (integrators/integrator.h);
// parse_integrator reads only these, so the warning about unread keys is the integrator's to give.
struct IntegratorDesc {
  std::string type = "pt";
  int max_depth = 1024;  // safety limit only; Russian roulette ends paths
  int rr_depth = 2;      // bounces before Russian roulette starts
  float clamp = 0.f;     // 0 = no clamping (unbiased default)
  FilterDesc filter;
};

// A physical sky's sun position: given, or computed from a place and a time (lights/solar_position.h).
struct SunPositionDesc {
  bool from_time = false;
  double azimuth = 180, elevation = 45;  // degrees: clockwise from north, above the horizon
  double latitude = 0, longitude = 0;    // degrees, north and east positive
  int year = 2000, month = 1, day = 1, hour = 12, minute = 0;
  double second = 0, utc_offset = 0;  // utc_offset in hours east of UTC
};

struct LightDesc {
  std::string name, type;  // point | spot | directional | environment | sky
  std::string json_path;
  Vec3 position{0.f}, direction{0.f, -1.f, 0.f};
  Color intensity{0.f}, irradiance{0.f}, radiance{0.f};
  float cone_angle = 30.f, cone_falloff = 5.f;  // spot, degrees (outer half-angle, soft edge width)
  float angular_diameter = 0.f;                 // directional, degrees
  std::string file;                             // image environment
  float scale = 1.f, rotation = 0.f;            // image environment, sky: multiplier; image: degrees about +Y
  // sky (Preetham 1999 + sun disk)
  float turbidity = 3.f;
  SunPositionDesc sun;
  Vec3 up{0.f, 1.f, 0.f}, north{0.f, 0.f, -1.f};
  Color ground_albedo{0.f};
  float sun_scale = 1.f;
  int resolution = 512;
};

struct ObjectDesc {
  std::string name, geometry, json_path;
  Mat4 transform{1.f};
  std::string material;                             // overrides every material of the geometry
  std::map<std::string, std::string> material_map;  // geometry material name -> scene material
  bool smooth_normals = true;                       // heightmaps: interpolated normals (false: flat cells)
};

struct MaterialDesc {
  std::string name, json_path;
  nlohmann::json tree;
};

struct SceneDesc {
  std::string file, base_dir;
  std::string source_hash;  // xxHash64 of the final JSON document (after --set)
  CameraDesc camera;
  FilmDesc film;
  IntegratorDesc integrator;
  uint32_t seed = 0;
  std::vector<LightDesc> lights;
  std::vector<ObjectDesc> objects;
  std::map<std::string, MaterialDesc> materials;
  std::vector<std::pair<std::string, std::vector<std::string>>> light_groups;  // group -> members
  nlohmann::json document;                                                     // the JSON as read, after overrides
};

// Most light groups a film holds (the default group of lights no group lists included); the frame
// reader refuses more (film.cpp).
inline constexpr size_t kMaxLightGroups = 4096;

// Parses a scene document. `file` names it in messages, `base_dir` resolves relative paths.
SceneDesc parse_scene(nlohmann::json document, const std::string& file, const std::string& base_dir);
// Reads and parses a scene file, applying --set overrides first.
SceneDesc load_scene(const std::string& path, const std::vector<std::string>& overrides);
class Params;
// The shared integrator settings of an `integrator` object (marks them read in `p`).
IntegratorDesc parse_integrator(const Params& p);
// The Params of a scene's `integrator` object (an empty object when the scene has none).
Params integrator_params(const SceneDesc& desc);

// Parses JSON text with a line/column message on a syntax error, too deep nesting or a number out of
// range (core/json.h parse_json).
nlohmann::json parse_json_text(const std::string& text, const std::string& file);

}  // namespace nytr::scene

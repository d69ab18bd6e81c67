// world/world.h — the runtime scene that integrators trace: geometry files mapped and handed to
// the intersector, instances, compiled materials, lights and camera.
//
// Built once from a SceneDesc; read-only and shared by every render task afterwards.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"
#include "core/progress.h"
#include "intersect/intersector.h"
#include "lights/lights.h"
#include "pbs/material.h"
#include "scene/scene.h"

namespace nytr::geometry {
class GeometryFile;
}
namespace nytr::heightmap {
class HeightmapFile;
}
namespace nytr::intersect {
struct HeightField;
}

namespace nytr::world {

// A pinhole perspective camera with a vertical field of view, or an orthographic one whose view is
// `ortho_height` scene units tall (map views); pixel (0, 0) is the top-left.
struct Camera {
  Vec3 position{0.f}, forward{0.f, 0.f, -1.f}, right{1.f, 0.f, 0.f}, up{0.f, 1.f, 0.f};
  float tan_half_fov = 0.5f, aspect = 1.f;
  bool orthographic = false;
  float half_height = 0.5f;  // orthographic: half the view's height
  int width = 1, height = 1;
  Camera() = default;
  Camera(const scene::CameraDesc& d, int width, int height);
  // Ray through film position (x, y) in pixels (continuous).
  intersect::Ray generate(Vec2 film) const;
  // The ray cone through one pixel (docs/RENDERING.md, texture filtering): its width at the camera
  // (orthographic: a pixel) and its spread angle (perspective: a pixel's angle at the centre).
  float cone_width() const { return orthographic ? 2.f * half_height / float(height) : 0.f; }
  float cone_spread() const { return orthographic ? 0.f : 2.f * tan_half_fov / float(height); }
  // Distance along the viewing axis (the depth.Z channel).
  float depth_of(const Vec3& p) const { return glm::dot(p - position, forward); }

  // Importance (world/camera.cpp; light tracing and bidirectional paths). Normalised to the whole
  // film, as pbrt's: a pixel's value is the sum of the splats it receives divided by its sample
  // count, when every camera sample of the image traces one light path. Perspective: a pinhole (a
  // delta in position), We = 1 / (A cos⁴θ) with A the film's area on the plane at distance 1, θ the
  // angle to the viewing axis. Orthographic: a delta in direction (forward), We = 1 / A with A the
  // view's area in scene units.
  //
  // The film position (pixels, continuous) a ray leaving the camera passes through; false when it
  // is outside the film or the ray cannot leave this camera (behind it; ortho: not along forward).
  bool raster_of(const intersect::Ray& ray, Vec2* film) const;
  // Importance of a ray leaving the camera (0 outside the film), with its film position.
  float We(const intersect::Ray& ray, Vec2* film = nullptr) const;
  // Densities generate() has for a ray: position w.r.t. area on the lens (pinhole: 1, a delta) or
  // the view plane (ortho: 1 / A), direction w.r.t. solid angle (perspective: 1 / (A cos³θ); ortho:
  // 1, a delta). Zero outside the film.
  void pdf_We(const intersect::Ray& ray, float* pdf_pos, float* pdf_dir) const;
  struct ImportanceSample {
    Vec3 wi{0.f};      // from the reference point towards the camera
    Vec3 p_lens{0.f};  // the camera point reached
    float dist = 0.f;  // to p_lens
    float Wi = 0.f;    // importance arriving along -wi (as We of the ray p_lens -> the point)
    float pdf = 0.f;   // density of the connection: perspective dist² / cos θ (solid angle at the
                       // point, of the pinhole's delta); orthographic 1 (a delta, no distance term)
    Vec2 film{0.f};    // film position, pixels
  };
  // The connection of a scene point to the camera (no random numbers: both cameras are deltas);
  // nullopt when the point is not seen through the film. The contribution of a light subpath
  // vertex with throughput β and BSDF value f towards the camera is β f |cos| Wi / pdf.
  std::optional<ImportanceSample> sample_Wi(const Vec3& p) const;
  // The film's area on the plane at distance 1 (perspective) or the view's area (orthographic).
  float film_area() const;
};

struct Instance {
  const geometry::GeometryFile* geometry = nullptr;     // a triangle mesh, or
  const intersect::HeightField* heightfield = nullptr;  // a height grid (one object, one material)
  Mat4 to_world{1.f}, to_object{1.f};
  glm::mat3 normal_to_world{1.f}, normal_to_object{1.f};
  bool identity = true;
  uint32_t object_id_base = 0;          // global object id = base + the file's per-triangle object id
  std::vector<uint32_t> material_ids;   // the file's material index -> World::materials index
  std::vector<int32_t> triangle_light;  // per triangle: index into World::lights, or -1 (empty: none)
};

// What integrators need at a hit.
struct SurfaceInteraction {
  Vec3 P{0.f}, Ng{0.f}, N{0.f};  // Ng: unit geometric normal by the winding (front side); N: shading, same side as Ng
  Vec2 uv{0.f};
  Vec3 dpdu{0.f}, dpdv{0.f};  // world-space dP/du, dP/dv: filled when the material needs differentials
  uint32_t instance = 0, object_id = 0, material_id = 0;
  int32_t light = -1;  // light index when the triangle emits
  const pbs::CompiledMaterial* material = nullptr;
};

struct World {
  scene::SceneDesc desc;
  Camera camera;
  std::vector<std::unique_ptr<geometry::GeometryFile>> geometry_files;
  std::vector<std::unique_ptr<heightmap::HeightmapFile>> heightmap_files;
  std::vector<std::unique_ptr<intersect::HeightField>> heightfields;
  std::unique_ptr<intersect::Intersector> intersector;
  std::vector<Instance> instances;
  std::vector<pbs::CompiledMaterial> materials;
  std::vector<std::unique_ptr<lights::EnvironmentMap>> environment_maps;
  lights::LightSet lights;
  std::vector<std::string> object_names, material_names, light_names, light_group_names;
  Bounds3 bounds;
  // Spawned rays start this far off the surface, times (1 + the largest coordinate): about a hundred
  // float ulps at any magnitude, so they do not re-hit their own triangle.
  float ray_epsilon = 1e-5f;

  ~World();
  SurfaceInteraction interaction(const intersect::Ray& ray, const intersect::Hit& hit) const;
  // The shading point of a hit, seen along `ray`: position, normal, uv and viewer direction always;
  // the uv footprint of a ray cone `footprint` wide at the hit (world units; docs/RENDERING.md) and
  // the object-space position and normal only when the material reads them.
  pbs::ShadingPoint shading_point(const SurfaceInteraction& si, const intersect::Ray& ray, float footprint) const;
  // A ray leaving P (offset along Ng to the side of `dir`).
  intersect::Ray spawn(const Vec3& P, const Vec3& Ng, const Vec3& dir) const;
  // A shadow ray from P towards a point at distance `dist` along `dir` (infinite for distant lights).
  intersect::Ray spawn_to(const Vec3& P, const Vec3& Ng, const Vec3& dir, float dist) const;
};

// Loads geometry, compiles materials, builds lights and the acceleration structure. Errors name the
// scene file and JSON path (or the geometry file).
std::unique_ptr<World> build_world(scene::SceneDesc desc, const ProgressFn& progress = {});

}  // namespace nytr::world

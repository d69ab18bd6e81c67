// lights/lights.h — the light sources of the physical renderer and their sampling.
//
// A closed family dispatched by value (STYLE.md): point, spot, directional/sun with an angular
// diameter, constant and image-based environment, and emissive triangles (area lights made from
// shade trees with an emission node). Every light answers: sample an incident direction at a point
// (with its solid-angle density, or a delta), evaluate the density of a direction found by BSDF
// sampling (for multiple importance sampling), and its power (for choosing a light).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"
#include "imageio/image.h"
#include "pbs/material.h"

namespace nytr::sampling {
class Distribution1D;
class Distribution2D;
}  // namespace nytr::sampling

namespace nytr::lights {

// A lat-long environment map (convention of sampling/spherical.h) with importance sampling.
//
// Radiance is bilinear between texel centres (wrapping in longitude, clamped at the poles), as
// other renderers filter their background: a 512x256 HDRI behind a model is smooth, not a mosaic.
// The sampling density stays piecewise constant per texel, with each texel's weight the integral of
// that bilinear radiance's luminance over the texel (the [1/8, 3/4, 1/8] tensor filter of the 3x3
// texels around it) times sin θ: positive wherever the radiance is, so light sampling, BSDF sampling
// and their MIS weights see the same function and the same density, and the estimate is unbiased.
//
// Texels that are negative or not finite (HDRIs have them: ringing of the camera's or the
// stitcher's resampling) are set to 0 at load, with a warning that says how many; a map in which
// one texel holds most of the power (a sun a texel wide) is warned about too.
class EnvironmentMap {
 public:
  // `source` names the map in warnings (its file).
  EnvironmentMap(std::shared_ptr<const imageio::Image> image, Color scale, const Mat4& rotation,
                 const std::string& source = "");
  ~EnvironmentMap();
  Color eval(const Vec3& world_dir) const;
  // Direction with density w.r.t. solid angle.
  Vec3 sample(Vec2 u, float* pdf) const;
  float pdf(const Vec3& world_dir) const;
  Color average() const { return average_; }
  // What the load found: texels set to 0, and the largest share of the power in one texel.
  size_t clamped_texels() const { return clamped_; }
  float max_texel_power_share() const { return max_share_; }

 private:
  Vec2 to_uv(const Vec3& world_dir) const;
  Color texel(int x, int y) const;
  int width_ = 0, height_ = 0;
  std::vector<float> rgb_;  // the image's texels, cleaned, times the scale
  Color average_{0.f};
  size_t clamped_ = 0;
  float max_share_ = 0.f;
  glm::mat3 to_map_, to_world_;
  std::unique_ptr<sampling::Distribution2D> dist_;
};

enum class LightType : uint8_t { point, spot, directional, constant_environment, image_environment, triangle };

struct Light {
  LightType type = LightType::point;
  uint32_t group = 0;  // light group index
  // point / spot: position, intensity (W/sr); spot: axis and cone cosines.
  Vec3 position{0.f}, axis{0.f, -1.f, 0.f};
  Color intensity{0.f};
  float cos_inner = 1.f, cos_outer = 1.f;
  // directional: `axis` points TOWARDS the light; `irradiance` on a surface facing it (W/m²);
  // cos_max = cos(angular radius) (1 = a delta light).
  Color irradiance{0.f};
  float cos_max = 1.f;
  // environment
  Color radiance{0.f};
  const EnvironmentMap* env = nullptr;
  // triangle: world-space vertices, uvs and the emitting material.
  Vec3 v0{0.f}, v1{0.f}, v2{0.f}, normal{0.f, 0.f, 1.f};
  Vec2 uv0{0.f}, uv1{0.f}, uv2{0.f};
  float area = 0.f;
  uint32_t object_id = 0;
  const pbs::CompiledMaterial* material = nullptr;
  bool two_sided = false;
  // Emitted radiance when it does not vary over the triangle (no textures): no shade-tree
  // evaluation per light sample. Set by LightSet::add.
  bool constant_emission = false;
  Color emission_front{0.f}, emission_back{0.f};

  bool is_delta() const {
    return type == LightType::point || type == LightType::spot || (type == LightType::directional && cos_max >= 1.f);
  }
  bool is_environment() const {
    return type == LightType::constant_environment || type == LightType::image_environment;
  }
  // The radiance of a directional light with an angular size (cos_max < 1) seen from inside its
  // cone: E / (π sin²θ). sin²θ is taken as (1 - cos)(1 + cos), both factors exact to rounding;
  // 1 - cos² loses ~1e-5 of the sun's radiance to the rounding of cos² unless the compiler fuses it.
  Color disk_radiance() const { return irradiance / (kPi * ((1.f - cos_max) * (1.f + cos_max))); }
};

struct LightSample {
  Color L{0.f};      // radiance arriving along wi (for delta lights: intensity / distance² or irradiance)
  Vec3 wi{0.f};      // towards the light
  float dist = 0.f;  // distance to the light point (infinity for distant lights)
  float pdf = 0.f;   // solid-angle density (1 for delta lights); excludes the light-choice probability
  bool delta = false;
};

// A ray leaving a light (light tracing, bidirectional paths, photon shooting). The flux (W) it
// carries, before the light-choice probability, is
//   Le * (n == 0 ? 1 : |dot(n, dir)|) / (pdf_pos * pdf_dir)
// (for distant lights the cosine with n = dir is 1); its expectation over sample_Le is the light's
// power (power(), up to the estimates documented there).
struct EmissionSample {
  Vec3 p{0.f};          // origin: a point on the light; distant lights (directional, sun, environment,
                        // sky): a point on the disk of the scene's bounding-sphere radius facing dir,
                        // one radius before the sphere's centre, so every ray crosses the whole scene
  Vec3 n{0.f};          // surface normal at p on the emitting side (triangles); distant lights: dir;
                        // point and spot: zero (no surface)
  Vec3 dir{0.f};        // unit direction the light travels
  Color Le{0.f};        // triangle: radiance along dir; point/spot: intensity (W/sr) along dir;
                        // directional (delta): irradiance; sun with size, environment: radiance
  float pdf_pos = 0.f;  // density of p w.r.t. area (delta position: 1)
  float pdf_dir = 0.f;  // density of dir w.r.t. solid angle (delta direction: 1)
  bool delta_pos = false, delta_dir = false;
  Vec2 uv{0.f};  // triangles: the surface uv at p (textured emission was evaluated there)
};

class LightSet {
 public:
  LightSet();
  ~LightSet();
  LightSet(LightSet&&) noexcept;
  LightSet& operator=(LightSet&&) noexcept;

  // Call once all lights are added; `scene_bounds` sizes distant lights' power estimates.
  void add(Light light);
  void finalize(const Bounds3& scene_bounds);

  size_t size() const { return lights_.size(); }
  const Light& operator[](size_t i) const { return lights_[i]; }
  // -1 when there is none (at most one environment light per scene).
  int environment_index() const { return env_index_; }

  // Chooses a light in proportion to its power; returns its index and probability, and, when
  // u_remapped is given, u re-stretched to [0, 1) within the chosen light's interval (so that one
  // number can choose the light and go on to sample a point on it).
  int choose(float u, float* pmf, float* u_remapped = nullptr) const;
  float choice_pmf(int index) const;

  std::optional<LightSample> sample_Li(const Light& light, const Vec3& p, Vec2 u) const;
  // Solid-angle density of sample_Li producing direction wi that hits `light`: for a triangle at
  // distance `dist` (the hit found by the BSDF ray), for the environment along wi.
  float pdf_Li(const Light& light, const Vec3& p, const Vec3& wi, float dist) const;
  // Radiance from the environment along a ray that escaped the scene.
  Color environment_Le(const Vec3& dir) const;
  // Lights a ray that escapes the scene can reach: the environment and suns of non-zero size.
  const std::vector<int>& escaped_lights() const { return escaped_; }
  // Radiance of one of those along an escaping direction.
  Color escaped_Le(const Light& light, const Vec3& dir) const;
  float power(const Light& light) const;

  // Emission sampling (lights/emission.cpp). u_pos chooses the point (on the triangle, on the
  // distant lights' disk), u_dir the direction (triangles: cosine-weighted about the emitting side's
  // normal, a two-sided triangle choosing its side with u_dir.x, probability 1/2 each; point: uniform
  // sphere; spot: uniform in the outer cone; sun with size: uniform in its cone; environments as
  // sample_Li, reversed). nullopt when the sample carries nothing (a degenerate triangle, a spot
  // with an empty cone, an environment direction of zero density). Choose the light with
  // choose() / choice_pmf() (by power) first.
  std::optional<EmissionSample> sample_Le(const Light& light, Vec2 u_pos, Vec2 u_dir) const;
  // Densities sample_Le would have for an emission from p (surface normal n on the emitting side;
  // triangles use their own normal and ignore n) along dir. The delta components come back as 1,
  // as sample_Le reports them, whatever p and dir are; a direction or point sample_Le cannot produce
  // gives 0.
  void pdf_Le(const Light& light, const Vec3& p, const Vec3& n, const Vec3& dir, float* pdf_pos, float* pdf_dir) const;
  // The bounding sphere distant lights are sized by (finalize()).
  Vec3 scene_center() const { return center_; }
  float scene_radius() const { return radius_; }

 private:
  std::vector<Light> lights_;
  std::unique_ptr<sampling::Distribution1D> choice_;
  int env_index_ = -1;
  std::vector<int> escaped_;
  Vec3 center_{0.f};
  float radius_ = 1.f;
};

}  // namespace nytr::lights

// integrators/bdpt/paths.h — the subpaths of bidirectional path tracing and light tracing
// (bdpt.h): vertices with their forward and reverse area densities, the random walks that make them,
// and the densities the MIS weights need. Internal to the integrators module.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "film/film.h"
#include "intersect/intersector.h"
#include "pbs/bsdf.h"
#include "sampling/sampler.h"
#include "world/world.h"

namespace nytr::integrators::bdpt {

enum class VertexType : uint8_t { camera, light, surface, escaped };

struct Vertex {
  VertexType type = VertexType::surface;
  Color beta{0.f};  // throughput of the subpath up to and including this vertex's generation
  Vec3 p{0.f};
  // Surfaces: geometric and shading normals (same side). Lights: the emitting side's normal (0 for
  // point and spot lights). Camera: its forward axis.
  Vec3 ng{0.f}, ns{0.f};
  Vec3 wo{0.f};                        // surfaces: towards the previous vertex of the subpath
  Vec3 dir{0.f};                       // escaped and distant light vertices: the direction light travels / the ray went
  bool delta = false;                  // surfaces: the walk left it by a delta lobe
  bool distant = false;                // lights: a distant light (directional, environment); escaped vertices too
  bool delta_light = false;            // lights: a delta in position or direction
  float pdf_fwd = 0.f, pdf_rev = 0.f;  // area densities (solid angle for escaped / distant vertices)
  // pdf_fwd as a projected-solid-angle density at the previous vertex: what the MIS ratios use when
  // this vertex is left by a delta lobe (see mis_weight). pdf_rev of a delta vertex is stored so.
  float pdf_fwd_psa = 0.f;
  // The part of the MIS weights' sum of density ratios that every strategy ending beyond this vertex
  // shares (accumulate_mis_sums; mis_weight says which).
  float mis_sum = 0.f;
  int light = -1;  // light vertices: the light; surfaces: the emitting triangle's light (-1: none)
  Color Le{0.f};   // camera-subpath surfaces on an emitter: the emission towards wo
  Vec2 uv{0.f};    // light vertices on triangles: the surface uv
  bool has_bsdf = false;
  pbs::BSDF bsdf;
  world::SurfaceInteraction si;

  bool connectible() const {
    if (type == VertexType::surface) return has_bsdf && bsdf.has_non_specular();
    if (type == VertexType::light) return !distant;
    return type == VertexType::camera;
  }
  bool has_surface_normal() const {
    return type == VertexType::surface || (type == VertexType::light && !distant && glm::dot(ng, ng) > 0.f);
  }
};

struct WalkSettings {
  int max_vertices = 0;
  int rr_depth = 2;
  pbs::TransportMode mode = pbs::TransportMode::radiance;
  float cone_width = 0.f, cone_spread = 0.f;  // texture footprint of the first ray
};

class Paths {
 public:
  explicit Paths(const world::World& w) : w_(w) {}
  const world::World& world() const { return w_; }

  // The camera subpath for a camera ray through film position `film` (pixels): z0 the camera, then
  // the random walk; the first hit's data goes to `rec`. Returns the vertex count.
  // With `first`: the camera ray's intersection already traced (`first_found`: whether it hit), as
  // Intersector::intersect_coherent gives it for a pixel's batch of camera rays.
  int camera_subpath(const intersect::Ray& ray, sampling::Sampler& sampler, const WalkSettings& ws,
                     std::vector<Vertex>& path, film::SampleRecord* rec, uint64_t& rays,
                     const intersect::Hit* first = nullptr, bool first_found = false) const;
  // The light subpath: y0 chosen by power and sampled by LightSet::sample_Le, then the random walk
  // with the light response. Returns the vertex count (0 when no light emits).
  int light_subpath(sampling::Sampler& sampler, const WalkSettings& ws, std::vector<Vertex>& path,
                    uint64_t& rays) const;

  // Solid-angle density `pdf` at `from` towards `to`, as the density of `to` (area, or unchanged for
  // escaped and distant vertices). With `to_delta` (`to` is a vertex of a specular chain) and a finite
  // `from`: the projected-solid-angle density at `from` instead (mis_weight says why).
  float convert(float pdf, const Vertex& from, const Vertex& to, bool to_delta = false) const;
  // Unit direction from `from` towards `to`.
  Vec3 toward(const Vertex& from, const Vertex& to) const;
  // Density (of `next`) with which `cur` would sample `next`, having been reached from `prev`
  // (surfaces: the BSDF's; lights: their emission's; the camera: its importance's).
  // `next_delta`: `next` is left by a delta lobe (its density in projected solid angle, as convert).
  float pdf(const Vertex& cur, const Vertex* prev, const Vertex& next, bool next_delta = false) const;
  // Density of a light (or emitter surface, or escaped vertex) `v` emitting towards `next`.
  float pdf_light(const Vertex& v, const Vertex& next, bool next_delta = false) const;
  // Density of choosing and sampling the light point `v` (area; distant lights: the direction's
  // solid-angle density summed over the lights a ray escaping along it reaches).
  float pdf_light_origin(const Vertex& v) const;
  // The camera's density for `next` (area; solid angle for escaped).
  float pdf_camera(const Vertex& next) const;
  // f at a surface vertex from direction wo to wi (world), with the shading-normal correction
  // for the light response (Veach 1997 §5.3) in importance mode.
  // With `pdf`: also the solid-angle density of sampling wi from wo there (what pdf() gives for
  // the vertex's own predecessor), from the same lobe evaluation.
  Color f(const Vertex& v, const Vec3& wi, pbs::TransportMode mode, float* pdf = nullptr) const;
  // Emission of a (finite) light vertex towards direction dir (radiance; point and spot: intensity).
  Color Le(const Vertex& v, const Vec3& dir) const;
  // Whether the straight segment between two vertices is unoccluded (traces one ray).
  bool visible(const Vertex& a, const Vertex& b, uint64_t& rays) const;

 private:
  void walk(intersect::Ray ray, Color beta, float pdf, sampling::Sampler& sampler, const WalkSettings& ws,
            std::vector<Vertex>& path, film::SampleRecord* rec, uint64_t& rays, const intersect::Hit* first = nullptr,
            bool first_found = false) const;
  const world::World& w_;
};

// Inline: every connection and MIS weight calls them several times.
inline Vec3 Paths::toward(const Vertex& from, const Vertex& to) const {
  if (to.type == VertexType::escaped) return to.dir;
  if (to.type == VertexType::light && to.distant) return -to.dir;
  if (from.type == VertexType::light && from.distant) return from.dir;
  return glm::normalize(to.p - from.p);
}

inline float Paths::convert(float pdf, const Vertex& from, const Vertex& to, bool to_delta) const {
  if (to.type == VertexType::escaped || (to.type == VertexType::light && to.distant)) return pdf;
  if (to_delta && to.type == VertexType::surface && !(from.type == VertexType::light && from.distant)) {
    if (!from.has_surface_normal()) return pdf;  // the camera, point and spot lights: solid angle
    const float c = std::abs(glm::dot(from.ng, toward(from, to)));
    return c > 0.f ? pdf / c : 0.f;
  }
  if (from.type == VertexType::light && from.distant) {
    // From a distant light the position on its disk carries the density: no distance term.
    return to.has_surface_normal() ? pdf * std::abs(glm::dot(to.ng, from.dir)) : pdf;
  }
  Vec3 d = to.p - from.p;
  float d2 = glm::dot(d, d);
  if (!(d2 > 0.f)) return 0.f;
  float inv = 1.f / d2;
  if (to.has_surface_normal()) pdf *= std::abs(glm::dot(to.ng, d * std::sqrt(inv)));
  return pdf * inv;
}

// The power heuristic's weight of strategy (s, t) by the recursive form, for the path made of
// light[0..s-1] (sampled light vertex light[0] when s == 1) and camera[0..t-1] (sampled camera
// vertex camera[0] when t == 1), joined between light[s-1] and camera[t-1].
//
// Specular chains. pbrt-v3 (and Mitsuba's BDPT) count a delta vertex's density as 1 but keep the
// area density of the step into it, cos_in cos_out / d² of the segment from the chain's end. When
// two strategies build the same chain from opposite ends (a caustic: light -> glass -> glass ->
// floor seen by the camera, against the camera subpath reaching the light through the glass), the
// true ratio of their densities has the chain's generalised geometry term in both numerator and
// denominator, and it cancels: what is left is the projected-solid-angle density of the step into
// the chain at each end (Veach 1997 §8.2's measure). The area form keeps 1/d² of the first segment
// at each end instead, which under a sphere resting on the floor (d of a few mm at the floor, some
// hundreds at the light) gives the camera-side strategy the weight by factors of 10^4 and its noise.
// So the step into a delta vertex is measured in projected solid angle at its finite end (both
// subpaths' stored densities and the connection's), which is exact for chains between media of
// equal index (the η² of étendue is ignored otherwise) and changes nothing when both strategies
// enter the chain from the same side. Distant lights keep the area form.
//
// Sample counts. A camera sample traces its light subpath with probability `light_paths` and joins
// the two subpaths' inner vertices (s >= 2, t >= 2) with probability `connections` given a light
// subpath; strategies are then taken 1 (s <= 1), light_paths (t = 1) or light_paths * connections
// (the others) times per camera sample, and the power heuristic weighs each strategy's density by
// its count, (n_i p_i)^2 / sum_j (n_j p_j)^2 (Veach 1997 §9.2.2, the multi-sample model). With both
// 1 (the default) every count is 1 and the weights are pbrt-v3's.
struct StrategyCounts {
  float light_paths = 1.f, connections = 1.f;
  float of(int s, int t) const { return s <= 1 ? 1.f : (t == 1 ? light_paths : light_paths * connections); }
  bool all_one() const { return light_paths == 1.f && connections == 1.f; }
};
// The recursive form. Strategy (s, t)'s weight is 1 / (1 + Σ_i c_i Π r_j): one term per other
// strategy that makes the same path, the product of the ratios r_j = (p_rev / p_fwd)² of the
// vertices between the two joins, times the squared ratio of their counts. Every ratio but those of
// the two vertices at each side of the join (whose reverse densities the join sets) is the
// subpath's own, and so is the count of every strategy that joins three or more vertices further
// in, so each subpath carries those sums in `mis_sum` (prefix sums, Veach 1997 §10.2 and the
// running quantities of Georgiev et al. 2012, "Implementing vertex connection and merging"), and
// a weight costs O(1) instead of a walk over both subpaths. accumulate_mis_sums fills them for a
// camera subpath (`camera_side`, from z0) or a light subpath (from y0), with the counts the weights
// will use; mis_weight reads them.
void accumulate_mis_sums(std::vector<Vertex>& path, bool camera_side, const StrategyCounts& counts = {});
// `pdf_at_pt` / `pdf_at_qs`, when not negative: the solid-angle BSDF densities at the connection's
// surface vertices towards each other, from their own predecessors (connect() has them from f).
// Both subpaths' `mis_sum` must be accumulate_mis_sums' with the same counts.
float mis_weight(const Paths& paths, const std::vector<Vertex>& light, const std::vector<Vertex>& camera,
                 const Vertex* sampled, int s, int t, const StrategyCounts& counts = {}, float pdf_at_pt = -1.f,
                 float pdf_at_qs = -1.f);

}  // namespace nytr::integrators::bdpt

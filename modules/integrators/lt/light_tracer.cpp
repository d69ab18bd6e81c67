#include "integrators/lt/light_tracer.h"

#include "core/check.h"
#include "film/film.h"
#include "integrators/bdpt/paths.h"
#include "integrators/filter.h"
#include "integrators/splat.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::integrators {

namespace {

using bdpt::Paths;
using bdpt::Vertex;
using bdpt::VertexType;

class LightTracer : public Integrator {
 public:
  explicit LightTracer(const scene::Params& p) : filter_(scene::parse_integrator(p).filter) {}
  std::string name() const override { return "lt"; }
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;

 private:
  PixelFilter filter_;
};

void LightTracer::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  const scene::IntegratorDesc& cfg = w.desc.integrator;
  Paths paths(w);
  bdpt::WalkSettings cam_ws, light_ws;
  cam_ws.max_vertices = 2;  // the camera and its ray's first hit
  cam_ws.cone_width = w.camera.cone_width();
  cam_ws.cone_spread = w.camera.cone_spread();
  light_ws.max_vertices = cfg.max_depth + 1;
  light_ws.rr_depth = cfg.rr_depth;
  light_ws.mode = pbs::TransportMode::importance;
  sampling::Sampler sampler(w.desc.seed, uint32_t(w.desc.film.spp));
  std::vector<Vertex> camera, light;
  std::vector<Color> groups(w.light_group_names.size());
  std::vector<PixelFilter::PixelWeight> weights;
  CheckContext& ctx = check_context();
  uint64_t rays = 0, nonfinite = 0;
  const int W = w.desc.film.width, H = w.desc.film.height;
  out.splats.set_image(W, H, int(groups.size()), 0);
  auto clamped = [&](Color c) {
    if (cfg.clamp > 0.f) {
      float m = max_component(c);
      if (m > cfg.clamp) c *= cfg.clamp / m;
    }
    return c;
  };

  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (uint32_t si = tile.sample_begin; si < tile.sample_end; ++si) {
        ctx.pixel_x = x;
        ctx.pixel_y = y;
        ctx.sample = int(si);
        sampler.start(IVec2(x, y), si);
        float fw = 1.f;
        const intersect::Ray ray = w.camera.generate(filter_.sample_film(x, y, sampler.get_pixel_2d(), &fw));
        film::SampleRecord rec;
        std::fill(groups.begin(), groups.end(), Color(0.f));
        // The camera ray: primary-hit data, and the light it sees directly.
        paths.camera_subpath(ray, sampler, cam_ws, camera, &rec, rays);
        if (camera.size() > 1) {
          const Vertex& v = camera[1];
          if (v.type == VertexType::escaped) {
            for (int li : w.lights.escaped_lights()) {
              Color c = clamped(w.lights.escaped_Le(w.lights[size_t(li)], v.dir)) * fw;
              if (!is_finite(c)) {
                ++nonfinite;
                continue;
              }
              rec.L += c;
              if (!groups.empty()) groups[w.lights[size_t(li)].group] += c;
            }
          } else if (v.light >= 0) {
            Color c = clamped(v.Le) * fw;
            if (is_finite(c)) {
              rec.L += c;
              if (!groups.empty()) groups[w.lights[size_t(v.light)].group] += c;
            } else {
              ++nonfinite;
            }
          }
          rec.emission = rec.L;
        }
        rec.light_groups = groups.empty() ? nullptr : groups.data();
        out.film.add_sample(x, y, rec);
        ++out.stats.camera_samples;

        // The light subpath (dimensions after the camera ray's), every surface vertex seen by the
        // camera.
        paths.light_subpath(sampler, light_ws, light, rays);
        ++out.stats.light_paths;
        if (light.empty()) continue;
        const int group = groups.empty() ? -1 : int(w.lights[size_t(light[0].light)].group);
        for (size_t i = 1; i < light.size(); ++i) {
          const Vertex& v = light[i];
          if (!v.connectible()) continue;
          auto ws = w.camera.sample_Wi(v.p);
          if (!ws) continue;
          Color f = paths.f(v, ws->wi, pbs::TransportMode::importance);
          if (is_black(f)) continue;
          Color c = v.beta * f * (std::abs(glm::dot(ws->wi, v.ns)) * ws->Wi / ws->pdf);
          if (is_black(c)) continue;
          if (!is_finite(c)) {
            ++nonfinite;
            continue;
          }
          Vertex cam;
          cam.type = VertexType::camera;
          cam.p = ws->p_lens;
          if (!paths.visible(v, cam, rays)) continue;
          c = clamped(c);
          const Category cat = i == 1 ? Category::direct : Category::indirect;
          weights.clear();
          filter_.splat_weights(ws->film, W, H, weights);
          for (const auto& pw : weights) out.splats.add(pw.x, pw.y, c * pw.weight, cat, group, -1);
        }
      }
  ctx = CheckContext{};
  out.stats.rays += rays;
  out.stats.nonfinite += nonfinite;
}

}  // namespace

std::vector<SettingDoc> light_tracer_settings() { return {}; }

std::unique_ptr<Integrator> make_light_tracer(const scene::Params& settings) {
  return std::make_unique<LightTracer>(settings);
}

}  // namespace nytr::integrators

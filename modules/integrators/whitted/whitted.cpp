#include "integrators/whitted/whitted.h"

#include "core/check.h"
#include "film/film.h"
#include "integrators/direct.h"
#include "integrators/filter.h"
#include "integrators/primary_hit.h"
#include "integrators/splat.h"
#include "sampling/sampler.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::integrators {

namespace {

class Whitted : public Integrator {
 public:
  explicit Whitted(const scene::Params& p)
      : filter_(scene::parse_integrator(p).filter), light_samples_(p.get_int("light_samples", 1, 1, 64)) {}
  std::string name() const override { return "whitted"; }
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;

 private:
  PixelFilter filter_;
  int light_samples_;
};

void Whitted::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  const scene::IntegratorDesc& cfg = w.desc.integrator;
  sampling::Sampler sampler(w.desc.seed, uint32_t(w.desc.film.spp));
  std::vector<Color> groups(w.light_group_names.size());
  CheckContext& ctx = check_context();
  uint64_t rays = 0, nonfinite = 0;
  const size_t nl = w.lights.size();
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (uint32_t s = tile.sample_begin; s < tile.sample_end; ++s) {
        ctx.pixel_x = x;
        ctx.pixel_y = y;
        ctx.sample = int(s);
        sampler.start(IVec2(x, y), s);
        float fw = 1.f;
        intersect::Ray ray = w.camera.generate(filter_.sample_film(x, y, sampler.get_pixel_2d(), &fw));
        float cone_width = w.camera.cone_width(), cone_spread = w.camera.cone_spread();
        std::fill(groups.begin(), groups.end(), Color(0.f));
        film::SampleRecord rec;
        Color beta(fw), split[3] = {Color(0.f), Color(0.f), Color(0.f)};
        auto add = [&](Color c, int light, int scatterings) {
          if (!is_finite(c)) {
            ++nonfinite;
            return;
          }
          if (cfg.clamp > 0.f) {
            float m = max_component(c);
            if (m > cfg.clamp) c *= cfg.clamp / m;
          }
          rec.L += c;
          split[std::min(scatterings, 2)] += c;
          if (light >= 0 && !groups.empty()) groups[w.lights[size_t(light)].group] += c;
        };
        int scatterings = 0;
        for (int depth = 0; depth < cfg.max_depth; ++depth) {
          intersect::Hit hit;
          ++rays;
          if (!w.intersector->intersect(ray, hit)) {
            for (int li : w.lights.escaped_lights())
              add(beta * w.lights.escaped_Le(w.lights[size_t(li)], ray.d), li, scatterings);
            break;
          }
          world::SurfaceInteraction si = w.interaction(ray, hit);
          const Vec3 wo = -ray.d;
          const pbs::CompiledMaterial& mat = *si.material;
          const float footprint = cone_width + cone_spread * hit.t;
          pbs::ShadingPoint sp;
          pbs::CompiledMaterial::Registers regs;
          if (mat.reads_shading_point()) {
            sp = w.shading_point(si, ray, footprint);
            mat.eval_textures(sp, regs);
          }
          if (depth == 0) record_primary_hit(w, si, rec);
          if (si.light >= 0) add(beta * mat.emission(regs, glm::dot(wo, si.Ng) > 0.f), si.light, scatterings);
          pbs::BSDF bsdf(Frame(si.N), si.Ng);
          mat.build_bsdf(sp, regs, bsdf);
          if (depth == 0) rec.albedo = bsdf.albedo();
          if (bsdf.lobe_count() == 0) break;
          if (bsdf.has_non_specular()) {
            // Every light, light_samples samples each (dimensions of their own per bounce).
            sampling::Sampler ls = sampler;
            ls.skip((1u << 20) + uint32_t(depth) * 2u * uint32_t(light_samples_ * int(nl)) - ls.dimension());
            const float inv = 1.f / float(light_samples_);
            for (size_t li = 0; li < nl; ++li)
              for (int k = 0; k < light_samples_; ++k) {
                DirectSample ds = sample_direct_light(w, si, bsdf, wo, int(li), 1.f, ls.get_2d(), rays, 1.f, false);
                if (ds.valid) add(beta * ds.L * inv, int(li), scatterings + 1);
              }
          }
          // Only delta lobes go on.
          float uc = sampler.get_1d();
          Vec2 u = sampler.get_2d();
          auto bs = bsdf.sample(wo, uc, u);
          if (!bs || !bs->is_specular() || is_black(bs->weight)) break;
          beta *= bs->weight;
          cone_width = footprint;
          ray = w.spawn(si.P, si.Ng, bs->wi);
          ++scatterings;
        }
        rec.emission = split[0];
        rec.direct = split[1];
        rec.indirect = split[2];
        rec.light_groups = groups.empty() ? nullptr : groups.data();
        out.film.add_sample(x, y, rec);
        ++out.stats.camera_samples;
      }
  ctx = CheckContext{};
  out.stats.rays += rays;
  out.stats.nonfinite += nonfinite;
}

}  // namespace

std::vector<SettingDoc> whitted_settings() {
  return {{"light_samples", "int", "1", "samples of every light per hit (1-64)"}};
}

std::unique_ptr<Integrator> make_whitted(const scene::Params& settings) { return std::make_unique<Whitted>(settings); }

}  // namespace nytr::integrators

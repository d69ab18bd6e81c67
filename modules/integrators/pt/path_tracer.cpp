#include "integrators/pt/path_tracer.h"

#include <algorithm>
#include <vector>

#include "core/check.h"
#include "film/film.h"
#include "integrators/camera_batch.h"
#include "integrators/direct.h"
#include "integrators/filter.h"
#include "integrators/indirect.h"
#include "integrators/primary_hit.h"
#include "integrators/splat.h"
#include "sampling/sampler.h"
#include "sampling/warps.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::integrators {

namespace {

// Spread angle (radians) of the ray cone after a diffuse or glossy bounce: textures seen through
// such bounces are integrated over a wide lobe anyway, so they are looked up blurred (cheaper, and
// no aliasing); 0.1 rad is a lobe a few degrees wide.
constexpr float kRoughSpread = 0.1f;

// First sampler dimension of the extra light samples (light_samples > 1): beyond the dimensions of
// any path (a bounce takes 7, max_depth is at most 65536).
constexpr uint32_t kExtraLightDimensions = 1u << 20;

// Accumulates one camera sample's contributions into its categories.
struct Contributions {
  Color L{0.f}, emission{0.f}, direct{0.f}, indirect{0.f};
  std::vector<Color>& groups;
  const world::World& w;
  float clamp;
  // The light breakdown (film effect channels), or null. Contributions that scattered at the
  // primary hit are split into its diffuse and glossy parts by `diffuse_share`: the ratio
  // f_diffuse / f of the primary hit at the direction the path (or the light sample) left it.
  film::EffectSample* fx = nullptr;
  Color diffuse_share{0.f};
  uint64_t nonfinite = 0;

  void add(Color c, int light, int scatterings) {
    // A NaN or infinity here is a bug upstream (a BSDF or light returning one): the contribution is
    // dropped and counted (TileStats::nonfinite, reported in the log and the EXR header).
    if (!is_finite(c)) {
      ++nonfinite;
      return;
    }
    if (clamp > 0.f) {
      float m = max_component(c);
      if (m > clamp) c *= clamp / m;
    }
    L += c;
    if (scatterings == 0)
      emission += c;
    else if (scatterings == 1)
      direct += c;
    else
      indirect += c;
    if (!groups.empty() && light >= 0) groups[w.lights[size_t(light)].group] += c;
    if (fx && scatterings > 0) {
      Color d = c * diffuse_share, g = c - d;
      (scatterings == 1 ? fx->direct_diffuse : fx->indirect_diffuse) += d;
      (scatterings == 1 ? fx->direct_specular : fx->indirect_specular) += g;
    }
  }
};

// Per channel a / b, 0 where b is 0, clamped to [0, 1].
Color share(const Color& a, const Color& b) {
  Color r(0.f);
  for (int i = 0; i < 3; ++i) r[i] = b[i] > 0.f ? std::clamp(a[i] / b[i], 0.f, 1.f) : 0.f;
  return r;
}

struct PtSettings {
  DirectMode direct = DirectMode::mis;
  int light_samples = 1;
  const Indirect* indirect = nullptr;  // null: the path goes on ("path")
};

// Light samples 2 .. light_samples at a vertex (each weighted 1 / light_samples). Out of line, so
// that the path loop of the default single light sample stays as compact as it was.
[[gnu::noinline]] void extra_light_samples(const world::World& w, const world::SurfaceInteraction& si,
                                           const pbs::BSDF& bsdf, const Vec3& wo, const sampling::Sampler& sampler,
                                           int depth, const PtSettings& pt, const Color& beta, Contributions& acc,
                                           uint64_t& rays) {
  const float light_count = float(pt.light_samples), inv = 1.f / light_count;
  const bool mis = pt.direct != DirectMode::light;
  const bool breakdown = acc.fx != nullptr;
  sampling::Sampler extra = sampler;
  extra.skip(kExtraLightDimensions + uint32_t(depth) * 2u * uint32_t(pt.light_samples) - extra.dimension());
  for (int k = 1; k < pt.light_samples; ++k) {
    DirectSample more = sample_direct(w, si, bsdf, wo, extra.get_2d(), rays, light_count, mis);
    if (breakdown && depth == 0) acc.fx->unshadowed += beta * more.unshadowed * inv;
    if (more.valid) acc.add(beta * more.L * inv, more.light, depth + 1);
  }
}

// One path from `ray` (a camera ray, or the ray whose first hit is a light query's point): its
// contributions go to `acc`, the first hit to `rec`. `first`, when given, is the ray's hit already
// traced (`first_found` whether there is one): camera rays are traced a pixel's batch at a time.
// The ray cone (cone_width, cone_spread) sets the texture filter width; it keeps its spread through
// specular bounces and widens to at least kRoughSpread after rough ones (docs/RENDERING.md).
// flatten: everything it calls is inlined into it (BSDF sampling, the hit's surface, the light
// sample, ray set-up), which GCC's heuristics otherwise leave as calls: 8 % less CPU time on the
// Cornell box (alternating single-thread runs; flattening render_tile as well gave nothing more).
[[gnu::flatten]] void trace_path(const world::World& w, intersect::Ray ray, float cone_width, float cone_spread,
                                 sampling::Sampler& sampler, Contributions& acc, film::SampleRecord& rec,
                                 uint64_t& rays, const PtSettings& pt, const intersect::Hit* first = nullptr,
                                 bool first_found = false) {
  const scene::IntegratorDesc& cfg = w.desc.integrator;
  // Whether BSDF-sampled hits on lights after a non-specular bounce count, and with which weight:
  // mis weighs them against the light samples, light drops them (the light samples have them),
  // bsdf takes them whole (there are no light samples).
  const bool nee = pt.direct != DirectMode::bsdf;
  const bool bsdf_hits = pt.direct != DirectMode::light;
  const float light_count = float(pt.light_samples);
  const std::vector<int>& escaped = w.lights.escaped_lights();
  CheckContext& ctx = check_context();
  const bool breakdown = acc.fx != nullptr;
  Color beta(1.f);
  float eta_scale = 1.f;
  bool specular_bounce = false;
  float prev_pdf = 0.f;
  Vec3 prev_P(0.f);

  for (int depth = 0;; ++depth) {
    ctx.bounce = depth;
    intersect::Hit hit;
    ++rays;
    const bool found = depth == 0 && first ? (hit = *first, first_found) : w.intersector->intersect(ray, hit);
    if (!found) {
      for (int li : escaped) {
        Color Le = w.lights.escaped_Le(w.lights[size_t(li)], ray.d);
        if (is_black(Le)) continue;
        float weight = 1.f;
        if (depth > 0 && !specular_bounce) {
          if (!bsdf_hits) continue;
          if (nee) {
            float light_pdf = w.lights.choice_pmf(li) * w.lights.pdf_Li(w.lights[size_t(li)], prev_P, ray.d, kInfinity);
            weight = power_heuristic(prev_pdf, light_count * light_pdf);
          }
        }
        acc.add(beta * Le * weight, li, depth);
      }
      break;
    }
    world::SurfaceInteraction si = w.interaction(ray, hit);
    const Vec3 wo = -ray.d;
    if (depth == 0) record_primary_hit(w, si, rec);
    const pbs::CompiledMaterial& mat = *si.material;
    const float footprint = cone_width + cone_spread * hit.t;
    pbs::ShadingPoint sp;
    pbs::CompiledMaterial::Registers regs;
    if (mat.reads_shading_point()) {
      sp = w.shading_point(si, ray, footprint);
      mat.eval_textures(sp, regs);
    }
    if (si.light >= 0) {
      Color Le = mat.emission(regs, glm::dot(wo, si.Ng) > 0.f);
      if (!is_black(Le)) {
        float weight = 1.f;
        if (depth > 0 && !specular_bounce) {
          if (nee) {
            float light_pdf =
                w.lights.choice_pmf(si.light) * w.lights.pdf_Li(w.lights[size_t(si.light)], prev_P, ray.d, hit.t);
            weight = power_heuristic(prev_pdf, light_count * light_pdf);
          }
          if (!bsdf_hits) weight = 0.f;
        }
        if (weight > 0.f) acc.add(beta * Le * weight, si.light, depth);
      }
    }
    if (depth + 1 >= cfg.max_depth) break;

    pbs::BSDF bsdf(Frame(si.N), si.Ng);
    mat.build_bsdf(sp, regs, bsdf);
    if (depth == 0) {
      rec.albedo = bsdf.albedo();
      if (breakdown) acc.fx->diffuse_albedo = bsdf.view_response().diffuse;
    }
    if (bsdf.lobe_count() == 0) break;

    // Next-event estimation. Dimensions are drawn even when unused so that every bounce
    // consumes the same sample dimensions.
    if (nee && bsdf.has_non_specular() && w.lights.size() > 0) {
      sampler.skip(1);  // the light-choice dimension: u_ls.x chooses the light (sample_direct)
      Vec2 u_ls = sampler.get_2d();
      DirectSample ds = sample_direct(w, si, bsdf, wo, u_ls, rays, light_count, bsdf_hits);
      if (pt.light_samples > 1) {
        // The further light samples take dimensions of their own, far past any bounce's, so that one
        // light sample keeps the dimensions (and the image) of before the setting existed.
        const float inv = 1.f / light_count;
        if (breakdown && depth == 0) {
          if (ds.valid) acc.diffuse_share = share(bsdf.f_diffuse(wo, ds.wi), bsdf.f(wo, ds.wi));
          acc.fx->unshadowed += beta * ds.unshadowed * inv;
        }
        if (ds.valid) acc.add(beta * ds.L * inv, ds.light, depth + 1);
        extra_light_samples(w, si, bsdf, wo, sampler, depth, pt, beta, acc, rays);
      } else {
        if (breakdown && depth == 0) {
          if (ds.valid) acc.diffuse_share = share(bsdf.f_diffuse(wo, ds.wi), bsdf.f(wo, ds.wi));
          acc.fx->unshadowed += beta * ds.unshadowed;
        }
        if (ds.valid) acc.add(beta * ds.L, ds.light, depth + 1);
      }
    } else {
      sampler.skip(3);
    }
    if (pt.indirect) {
      Color Li(0.f);
      if (pt.indirect->terminate(w, si, bsdf, wo, depth, &Li)) {
        acc.add(beta * Li, -1, depth + 2);
        break;
      }
    }

    // A lone Lambert lobe ignores the lobe-choice number: do not compute it.
    bool needs_uc = bsdf.lobe_count() > 1 || (bsdf.flags() & (pbs::kGlossy | pbs::kSpecular));
    float uc = needs_uc ? sampler.get_1d() : (sampler.skip(1), 0.5f);
    Vec2 u = sampler.get_2d();
    auto bs = bsdf.sample(wo, uc, u);
    if (!bs || is_black(bs->weight)) break;
    if (breakdown && depth == 0)  // the rest of the path leaves the primary hit along bs->wi
      acc.diffuse_share = bs->is_specular() ? Color(0.f) : share(bsdf.f_diffuse(wo, bs->wi), bsdf.f(wo, bs->wi));
    beta *= bs->weight;
    specular_bounce = bs->is_specular();
    cone_width = footprint;
    if (!specular_bounce) cone_spread = std::max(cone_spread, kRoughSpread);
    prev_pdf = bs->pdf;
    prev_P = si.P;
    if (bs->flags & pbs::kTransmission) eta_scale *= sqr(bs->eta);
    ray = w.spawn(si.P, si.Ng, bs->wi);

    // Russian roulette: survival sqrt(max throughput), with the η² radiance scaling of refraction
    // undone (pbrt-v4). The square root (Cycles' rule) keeps dim paths alive longer than survival =
    // throughput: on the Cornell box it gives 4 % less error for 2 % fewer rays than that rule does
    // from one bounce later (docs/RENDERING.md).
    const float rr_throughput = max_component(beta * eta_scale);
    if (depth + 1 >= cfg.rr_depth && rr_throughput < 1.f) {
      const float survive = std::sqrt(rr_throughput);
      if (sampler.get_1d() >= survive) break;
      beta *= 1.f / survive;
    } else {
      sampler.skip(1);
    }
  }
}

// The light leaving the first hit of `ray` back along it, by `samples` paths from that hit (the
// radiance query), as a pure function of (scene seed, query, samples).
RadianceEstimate estimate_light(const world::World& w, const PtSettings& pt, const intersect::Ray& ray,
                                float cone_width, float cone_spread, uint32_t query, uint32_t samples) {
  RadianceEstimate out;
  out.groups.assign(w.light_group_names.size(), Color(0.f));
  if (samples == 0) return out;
  sampling::Sampler sampler(w.desc.seed, samples);
  std::vector<Color> groups(out.groups.size());
  uint64_t rays = 0;
  for (uint32_t s = 0; s < samples; ++s) {
    // Queries number their own "pixels" (row -1, below every camera pixel); dimensions 0-1 are the
    // camera's film position, so paths use the same dimensions as a camera path after its ray.
    sampler.start(IVec2(int(query & 0x7fffffffu), -1), s);
    sampler.skip(2);
    std::fill(groups.begin(), groups.end(), Color(0.f));
    film::EffectSample fx;
    Contributions acc{Color(0.f), Color(0.f), Color(0.f), Color(0.f), groups, w, w.desc.integrator.clamp};
    acc.fx = &fx;
    film::SampleRecord rec;
    trace_path(w, ray, cone_width, cone_spread, sampler, acc, rec, rays, pt);
    out.hit = out.hit || rec.hit;
    out.add_sample(acc.L, acc.emission, acc.direct, acc.indirect, fx, groups);
  }
  out.divide(samples);
  out.rays = rays;
  return out;
}

class PathTracer : public Integrator {
 public:
  PathTracer(const scene::Params& p, std::unique_ptr<Indirect> indirect)
      : filter_(scene::parse_integrator(p).filter), indirect_(std::move(indirect)) {
    const std::string direct = p.get_string("direct", "mis");
    if (direct == "mis")
      settings_.direct = DirectMode::mis;
    else if (direct == "light")
      settings_.direct = DirectMode::light;
    else if (direct == "bsdf")
      settings_.direct = DirectMode::bsdf;
    else
      p.fail("direct", "unknown direct-light module '" + direct + "'; valid: mis, light, bsdf");
    settings_.light_samples = p.get_int("light_samples", 1, 1, 64);
    if (!indirect_) {
      const std::string name = p.get_string("indirect", "path");
      const auto& mods = indirect_modules();
      auto it = std::find_if(mods.begin(), mods.end(), [&](const IndirectInfo& m) { return m.name == name; });
      if (it == mods.end()) {
        std::string valid;
        for (const IndirectInfo& m : mods) valid += (valid.empty() ? "" : ", ") + m.name;
        p.fail("indirect", "unknown indirect module '" + name + "'; valid: " + valid);
      }
      indirect_ = it->make(p);
    }
    settings_.indirect = indirect_.get();
  }
  std::string name() const override { return "pt"; }
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;

 private:
  PixelFilter filter_;
  std::unique_ptr<Indirect> indirect_;
  PtSettings settings_;
};

void PathTracer::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  film::Film& film = out.film;
  sampling::Sampler sampler(w.desc.seed, uint32_t(w.desc.film.spp));
  std::vector<Color> groups(w.light_group_names.size());
  CheckContext& ctx = check_context();
  uint64_t rays = 0, nonfinite = 0;
  const bool breakdown = film.layout().effect_channels;

  CameraBatch batch;  // a pixel's camera rays, traced together

  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      for (uint32_t s = tile.sample_begin; s < tile.sample_end; ++s) {
        const uint32_t b = batch.next(w, filter_, sampler, x, y, s, tile.sample_begin, tile.sample_end);
        ctx.pixel_x = x;
        ctx.pixel_y = y;
        ctx.sample = int(s);
        sampler.start(IVec2(x, y), s);
        std::fill(groups.begin(), groups.end(), Color(0.f));
        Contributions acc{Color(0.f), Color(0.f), Color(0.f), Color(0.f), groups, w, w.desc.integrator.clamp};
        film::SampleRecord rec;
        film::EffectSample fx;
        if (breakdown) {
          acc.fx = &fx;
          rec.fx = &fx;
        }
        trace_path(w, batch.rays[b], w.camera.cone_width(), w.camera.cone_spread(), sampler, acc, rec, rays, settings_,
                   &batch.hits[b], batch.found[b] != 0);
        rec.L = acc.L;
        rec.emission = acc.emission;
        rec.direct = acc.direct;
        rec.indirect = acc.indirect;
        if (const float fw = batch.filter_weights[b]; fw != 1.f) {
          // A filter with negative lobes: the sample's radiance carries the sign and normalisation.
          for (Color* c : {&rec.L, &rec.emission, &rec.direct, &rec.indirect}) *c *= fw;
          for (Color& g : groups) g *= fw;
          if (breakdown)
            for (Color* c :
                 {&fx.direct_diffuse, &fx.direct_specular, &fx.indirect_diffuse, &fx.indirect_specular, &fx.unshadowed})
              *c *= fw;
        }
        rec.light_groups = groups.empty() ? nullptr : groups.data();
        film.add_sample(x, y, rec);
        nonfinite += acc.nonfinite;
        ++out.stats.camera_samples;
      }
    }
  }
  ctx = CheckContext{};
  out.stats.rays += rays;
  out.stats.nonfinite += nonfinite;
}

class PathTracerQuery : public RadianceQuery {
 public:
  explicit PathTracerQuery(const world::World& w) : w_(w) {}
  RadianceEstimate radiance(const Vec3& x, const Vec3& omega, float cone_width, float cone_spread, uint32_t query,
                            uint32_t samples) const override {
    intersect::Ray ray;
    ray.o = x;
    ray.d = omega;
    return estimate_light(w_, settings_, ray, cone_width, cone_spread, query, samples);
  }
  RadianceEstimate irradiance(const Vec3& x, const Vec3& n, uint32_t query, uint32_t samples) const override {
    // E = ∫ L cos dω = π E_cos[L]: cosine-weighted directions (dimensions 0-1 of row -2), each
    // traced on with the rest of its sample's dimensions.
    RadianceEstimate out;
    out.groups.assign(w_.light_group_names.size(), Color(0.f));
    if (samples == 0) return out;
    sampling::Sampler sampler(w_.desc.seed, samples);
    std::vector<Color> groups(out.groups.size());
    const Frame frame(n);
    for (uint32_t s = 0; s < samples; ++s) {
      sampler.start(IVec2(int(query & 0x7fffffffu), -2), s);
      Vec3 d = frame.to_world(sampling::square_to_cosine_hemisphere(sampler.get_2d()));
      intersect::Ray ray = w_.spawn(x, n, d);
      std::fill(groups.begin(), groups.end(), Color(0.f));
      film::EffectSample fx;
      Contributions acc{Color(0.f), Color(0.f), Color(0.f), Color(0.f), groups, w_, w_.desc.integrator.clamp};
      acc.fx = &fx;
      film::SampleRecord rec;
      trace_path(w_, ray, 0.f, kRoughSpread, sampler, acc, rec, out.rays, settings_);
      out.hit = out.hit || rec.hit;
      out.L += acc.L;
      out.emission += acc.emission;
      out.direct += acc.direct;
      out.indirect += acc.indirect;
      for (size_t g = 0; g < groups.size(); ++g) out.groups[g] += groups[g];
    }
    const float k = kPi / float(samples);
    for (Color* c : {&out.L, &out.emission, &out.direct, &out.indirect}) *c *= k;
    for (Color& g : out.groups) g *= k;
    return out;
  }

 private:
  const world::World& w_;
  PtSettings settings_;
};

}  // namespace

const std::vector<IndirectInfo>& indirect_modules() {
  static const std::vector<IndirectInfo> mods = {
      {"path", "the path goes on by BSDF sampling", [](const scene::Params&) { return std::unique_ptr<Indirect>(); }},
  };
  return mods;
}

std::vector<SettingDoc> path_tracer_settings() {
  return {
      {"direct", "string", "mis",
       "direct light: mis (light samples and BSDF hits, power heuristic) | light (light samples only) | bsdf "
       "(BSDF sampling only: delta lights are not reached)"},
      {"light_samples", "int", "1", "light samples per vertex (1-64)"},
      {"indirect", "string", "path", "indirect light: path (the path goes on)"},
  };
}

std::unique_ptr<Integrator> make_path_tracer(const scene::Params& settings) {
  return std::make_unique<PathTracer>(settings, nullptr);
}

std::unique_ptr<Integrator> make_path_tracer(const scene::Params& settings, std::unique_ptr<Indirect> indirect) {
  return std::make_unique<PathTracer>(settings, std::move(indirect));
}

std::unique_ptr<RadianceQuery> make_path_tracer_query(const world::World& world) {
  return std::make_unique<PathTracerQuery>(world);
}

}  // namespace nytr::integrators

#include "integrators/bdpt/bdpt.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"
#include "film/film.h"
#include "integrators/bdpt/paths.h"
#include "integrators/camera_batch.h"
#include "integrators/direct.h"
#include "integrators/filter.h"
#include "integrators/splat.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::integrators {

namespace {

using bdpt::Paths;
using bdpt::Vertex;
using bdpt::VertexType;

// Sampler dimensions: the camera subpath from 0 (4 per bounce), the light subpath from
// kLightDimensions (5, then 4 per bounce), the light samples of s = 1 from kConnectDimensions
// (3 per camera vertex), the light breakdown's unshadowed light sample from kBreakdownDimensions,
// the choices of light_paths and connections below 1 from kCountDimensions (2).
// Far apart (max_depth is at most 65536), so no subpath's length shifts another's dimensions.
constexpr uint32_t kLightDimensions = 1u << 20;
constexpr uint32_t kConnectDimensions = 1u << 21;
constexpr uint32_t kBreakdownDimensions = 1u << 22;
constexpr uint32_t kCountDimensions = 1u << 23;

Category category_of(int scatterings) {
  return scatterings == 0 ? Category::emission : (scatterings == 1 ? Category::direct : Category::indirect);
}

struct Contribution {
  Color L{0.f};
  float weight = 0.f;     // the MIS weight already in L
  Color unweighted{0.f};  // L before the weight
  int light = -1;
  bool splat = false;
  Vec2 film{0.f};
  // For the light breakdown: t = 2, the direction the path leaves the primary hit z1 by (towards
  // the light side); t = 1, the direction from the splatted vertex towards the lens.
  Vec3 dir{0.f};
};

// Per channel f_diffuse / f of `bsdf` from wo to wi, clamped to [0, 1] (0 where f is 0): the share of
// a contribution through that scattering which the surface's diffuse lobes carry.
Color diffuse_share(const pbs::BSDF& bsdf, const Vec3& wo, const Vec3& wi) {
  const Color d = bsdf.f_diffuse(wo, wi), f = bsdf.f(wo, wi);
  Color r(0.f);
  for (int i = 0; i < 3; ++i) r[i] = f[i] > 0.f ? std::clamp(d[i] / f[i], 0.f, 1.f) : 0.f;
  return r;
}

class Bdpt : public Integrator {
 public:
  explicit Bdpt(const scene::Params& p) : filter_(scene::parse_integrator(p).filter) {
    strategies_ = p.get_bool("strategies", false);
    counts_.light_paths = p.get_float("light_paths", 1.f, 1e-3f, 1.f);
    counts_.connections = p.get_float("connections", 1.f, 1e-3f, 1.f);
    strategy_depth_ = p.get_int("strategy_depth", 4, 0, 16);
    if (strategies_) {
      for (int depth = 0; depth <= strategy_depth_; ++depth)
        for (int s = 0; s <= depth + 2; ++s) {
          const int t = depth + 2 - s;
          if (t < 1 || (s == 1 && t == 1)) continue;
          layers_.push_back("strategy.s" + std::to_string(s) + "t" + std::to_string(t));
        }
      layers_.push_back("strategy.longer");
      // Veach's unweighted images: each strategy's own estimate of the paths it can sample (those
      // of its length, less what it cannot reach: s = 0 no delta light, t = 1 nothing seen
      // through a delta lobe); on a scene every strategy reaches, all of one length converge to
      // the same image.
      weighted_layers_ = int(layers_.size());
      for (int i = 0; i + 1 < weighted_layers_; ++i) layers_.push_back("unweighted." + layers_[size_t(i)].substr(9));
    }
  }
  std::string name() const override { return "bdpt"; }
  std::vector<std::string> extra_layers() const override { return layers_; }
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;

 private:
  // The layer of strategy (s, t), or the "longer" one.
  int layer_of(int s, int t) const {
    if (!strategies_) return -1;
    const int depth = s + t - 2;
    if (depth > strategy_depth_) return weighted_layers_ - 1;
    // Layers of depth d: s = 0, 2, 3, .., d + 1 (t >= 1, without (1, 1)): d + 2 of them, d + 1 at depth 0.
    int index = 0;
    for (int d = 0; d < depth; ++d) index += d == 0 ? 1 : d + 2;
    int k = 0;
    for (int ss = 0; ss < s; ++ss)
      if (depth + 2 - ss >= 1 && !(ss == 1 && depth == 0)) ++k;
    return index + k;
  }
  // The unweighted layer of strategy (s, t), -1 when there is none.
  int unweighted_layer_of(int s, int t) const {
    if (!strategies_ || s + t - 2 > strategy_depth_) return -1;
    return weighted_layers_ + layer_of(s, t);
  }
  // One strategy's MIS-weighted contribution (nothing when it does not apply).
  // `aux` is a sampler of the current pixel and sample (restarted at the dimensions it needs),
  // `sampled` scratch space for the vertex s = 1 and t = 1 sample.
  Contribution connect(const Paths& paths, const std::vector<Vertex>& light, const std::vector<Vertex>& camera, int s,
                       int t, sampling::Sampler& aux, IVec2 pixel, uint32_t sample, Vertex& sampled,
                       const Splats& splats, uint64_t& rays) const;

  PixelFilter filter_;
  bdpt::StrategyCounts counts_;
  bool strategies_ = false;
  int strategy_depth_ = 4;
  int weighted_layers_ = 0;
  std::vector<std::string> layers_;
};

[[gnu::flatten]] Contribution Bdpt::connect(const Paths& paths, const std::vector<Vertex>& light,
                                            const std::vector<Vertex>& camera, int s, int t, sampling::Sampler& aux,
                                            IVec2 pixel, uint32_t sample, Vertex& sampled, const Splats& splats,
                                            uint64_t& rays) const {
  const world::World& w = paths.world();
  Contribution c;
  const Vertex* sampled_ptr = nullptr;
  float pdf_at_pt = -1.f, pdf_at_qs = -1.f;  // the BSDF densities f gave at the joined surfaces
  sampled.delta = false;
  sampled.pdf_rev = 0.f;
  if (s == 0) {
    // The camera subpath reached a light (an emitter, or escaped to the distant lights).
    const Vertex& pt = camera[size_t(t - 1)];
    if (pt.type == VertexType::escaped) {
      c.L = pt.beta * pt.Le;
    } else if (pt.type == VertexType::surface && pt.light >= 0) {
      c.L = pt.beta * pt.Le;
      c.light = pt.light;
    } else {
      return c;
    }
  } else if (t == 1) {
    // y_{s-1} seen by the camera: splatted.
    const Vertex& qs = light[size_t(s - 1)];
    if (!qs.connectible()) return c;
    auto ws = w.camera.sample_Wi(qs.p);
    if (!ws) return c;
    splats.prefetch(int(std::floor(ws->film.x)), int(std::floor(ws->film.y)));
    sampled.type = VertexType::camera;
    sampled.p = ws->p_lens;
    sampled.ng = sampled.ns = w.camera.forward;
    sampled.light = -1;
    sampled.distant = sampled.delta_light = false;
    sampled.pdf_fwd = 0.f;
    sampled.beta = Color(ws->Wi / ws->pdf);
    Color f = qs.type == VertexType::surface ? paths.f(qs, ws->wi, pbs::TransportMode::importance, &pdf_at_qs)
                                             : paths.Le(qs, ws->wi);
    if (is_black(f)) return c;
    const float cos = qs.type == VertexType::surface ? std::abs(glm::dot(ws->wi, qs.ns))
                      : qs.has_surface_normal()      ? std::abs(glm::dot(ws->wi, qs.ng))
                                                     : 1.f;
    c.L = qs.beta * f * sampled.beta * cos;
    if (is_black(c.L) || !paths.visible(qs, sampled, rays)) return Contribution{};
    c.splat = true;
    c.film = ws->film;
    c.dir = ws->wi;
    sampled_ptr = &sampled;
  } else if (s == 1) {
    // A light sample from z_{t-1} (next-event estimation).
    const Vertex& pt = camera[size_t(t - 1)];
    if (!pt.connectible()) return c;
    const lights::LightSet& ls = w.lights;
    aux.start(pixel, sample, kConnectDimensions + 3u * uint32_t(t));
    float u_choose = aux.get_1d();
    Vec2 u = aux.get_2d();
    float pmf = 0.f;
    int li = ls.choose(u_choose, &pmf);
    if (li < 0 || !(pmf > 0.f)) return c;
    const lights::Light& l = ls[size_t(li)];
    auto li_s = ls.sample_Li(l, pt.p, u);
    if (!li_s || !(li_s->pdf > 0.f) || is_black(li_s->L)) return c;
    sampled.type = VertexType::light;
    sampled.light = li;
    sampled.distant = l.type == lights::LightType::directional || l.is_environment();
    sampled.delta_light = li_s->delta;
    if (sampled.distant) {
      sampled.dir = -li_s->wi;
      sampled.p = pt.p + li_s->wi * (2.f * ls.scene_radius());
      sampled.ng = sampled.ns = Vec3(0.f);
    } else {
      sampled.p = pt.p + li_s->wi * li_s->dist;
      sampled.ng = sampled.ns = l.type == lights::LightType::triangle
                                    ? (glm::dot(li_s->wi, l.normal) < 0.f ? l.normal : -l.normal)
                                    : Vec3(0.f);
    }
    sampled.beta = li_s->L / (pmf * li_s->pdf);
    sampled.pdf_fwd = paths.pdf_light_origin(sampled);
    Color f = paths.f(pt, li_s->wi, pbs::TransportMode::radiance, &pdf_at_pt);
    c.L = pt.beta * f * sampled.beta * std::abs(glm::dot(li_s->wi, pt.ns));
    if (is_black(c.L)) return Contribution{};
    ++rays;
    if (w.intersector->occluded(w.spawn_to(pt.p, pt.ng, li_s->wi, li_s->dist))) return Contribution{};
    c.light = li;
    c.dir = li_s->wi;
    sampled_ptr = &sampled;
  } else {
    // y_{s-1} and z_{t-1} joined by a shadow ray.
    const Vertex& qs = light[size_t(s - 1)];
    const Vertex& pt = camera[size_t(t - 1)];
    if (!qs.connectible() || !pt.connectible() || qs.type != VertexType::surface) return c;
    Vec3 d = qs.p - pt.p;
    float d2 = glm::dot(d, d);
    if (!(d2 > 0.f)) return c;
    Vec3 wn = d / std::sqrt(d2);  // from pt towards qs
    Color fq = paths.f(qs, -wn, pbs::TransportMode::importance, &pdf_at_qs);
    Color fp = paths.f(pt, wn, pbs::TransportMode::radiance, &pdf_at_pt);
    const float g = std::abs(glm::dot(wn, qs.ns)) * std::abs(glm::dot(wn, pt.ns)) / d2;
    c.L = qs.beta * fq * fp * pt.beta * g;
    if (is_black(c.L) || !paths.visible(qs, pt, rays)) return Contribution{};
    c.dir = wn;
  }
  if (s > 0) c.light = s == 1 ? (sampled_ptr ? sampled_ptr->light : light[0].light) : light[0].light;
  // A strategy taken n < 1 times per camera sample: its estimate is f / (n p) when it is taken.
  if (!counts_.all_one()) c.L *= 1.f / counts_.of(s, t);
  c.weight = bdpt::mis_weight(paths, light, camera, sampled_ptr, s, t, counts_, pdf_at_pt, pdf_at_qs);
  c.unweighted = c.L;
  c.L *= c.weight;
  return c;
}

void Bdpt::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  film::Film& film = out.film;
  const scene::IntegratorDesc& cfg = w.desc.integrator;
  Paths paths(w);
  bdpt::WalkSettings cam_ws, light_ws;
  // At most max_depth scattering events: max_depth + 1 camera-side vertices besides the camera,
  // max_depth light-side ones besides the light point.
  cam_ws.max_vertices = cfg.max_depth + 2;
  cam_ws.rr_depth = cfg.rr_depth;
  cam_ws.cone_width = w.camera.cone_width();
  cam_ws.cone_spread = w.camera.cone_spread();
  light_ws.max_vertices = cfg.max_depth + 1;
  light_ws.rr_depth = cfg.rr_depth;
  light_ws.mode = pbs::TransportMode::importance;
  sampling::Sampler sampler(w.desc.seed, uint32_t(w.desc.film.spp));
  sampling::Sampler aux = sampler;  // the light subpath's and the light samples' dimensions
  std::vector<Vertex> camera, light;
  camera.reserve(16);
  light.reserve(16);
  Vertex sampled;
  std::vector<Color> groups(w.light_group_names.size());
  std::vector<PixelFilter::PixelWeight> weights;
  CheckContext& ctx = check_context();
  uint64_t rays = 0, nonfinite = 0;
  const int W = w.desc.film.width, H = w.desc.film.height;
  // The light breakdown (film effect channels, what the effector's path C reads), as pt defines
  // it: each contribution's direct or indirect part split by the diffuse share of the surface the
  // camera sees at the direction the path leaves it (a splat: at the splatted vertex), the
  // unshadowed direct light there by one light sample, and its diffuse albedo.
  const bool breakdown = film.layout().effect_channels;
  out.splats.set_image(W, H, int(groups.size()), int(layers_.size()), breakdown);

  CameraBatch batch;  // a pixel's camera rays, traced together as pt's are

  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (uint32_t si = tile.sample_begin; si < tile.sample_end; ++si) {
        const uint32_t b = batch.next(w, filter_, sampler, x, y, si, tile.sample_begin, tile.sample_end);
        ctx.pixel_x = x;
        ctx.pixel_y = y;
        ctx.sample = int(si);
        sampler.start(IVec2(x, y), si);
        const float fw = batch.filter_weights[b];
        film::SampleRecord rec;
        paths.camera_subpath(batch.rays[b], sampler, cam_ws, camera, &rec, rays, &batch.hits[b], batch.found[b] != 0);
        bdpt::accumulate_mis_sums(camera, true, counts_);
        // With light_paths or connections below 1, whether this sample takes them (StrategyCounts).
        bool traces_light = true, joins_inner = true;
        if (!counts_.all_one()) {
          aux.start(IVec2(x, y), si, kCountDimensions);
          traces_light = aux.get_1d() < counts_.light_paths;
          joins_inner = aux.get_1d() < counts_.connections;
        }
        light.clear();
        if (traces_light) {
          aux.start(IVec2(x, y), si, kLightDimensions);
          paths.light_subpath(aux, light_ws, light, rays);
          bdpt::accumulate_mis_sums(light, false, counts_);
          ++out.stats.light_paths;
        }

        std::fill(groups.begin(), groups.end(), Color(0.f));
        Color L(0.f), split[3] = {Color(0.f), Color(0.f), Color(0.f)};
        const int nt = int(camera.size()), ns = int(light.size());
        film::EffectSample fx;
        const Vertex* z1 = nullptr;  // the primary hit, when it has a BSDF (breakdown only)
        Color walk_share(0.f);       // the diffuse share at z1 along the camera subpath's next step
        if (breakdown && nt >= 2 && camera[1].type == VertexType::surface && camera[1].has_bsdf) {
          z1 = &camera[1];
          fx.diffuse_albedo = z1->bsdf.view_response().diffuse;
          if (nt >= 3 && !z1->delta) walk_share = diffuse_share(z1->bsdf, z1->wo, paths.toward(*z1, camera[2]));
          if (z1->bsdf.has_non_specular() && w.lights.size() > 0) {
            aux.start(IVec2(x, y), si, kBreakdownDimensions);
            const DirectSample ds = sample_direct(w, z1->si, z1->bsdf, z1->wo, aux.get_2d(), rays);
            if (is_finite(ds.unshadowed)) fx.unshadowed = z1->beta * ds.unshadowed * fw;
          }
        }
        // s = 1 samples a light of its own: it needs no light subpath.
        const int s_max = traces_light ? ns : std::min(1, int(w.lights.size()));
        for (int t = 1; t <= nt; ++t)
          for (int s = 0; s <= s_max; ++s) {
            const int depth = s + t - 2;
            if (depth < 0 || depth > cfg.max_depth || (s == 1 && t == 1)) continue;
            if (s >= 2 && t >= 2 && !joins_inner) continue;
            // What connect() would refuse at once, refused here: most (s, t) of a sample do not apply
            // (s = 0 off the lights, vertices left by a delta lobe), and the call is not free.
            const Vertex& zt = camera[size_t(t - 1)];
            if (s == 0 ? !(zt.type == VertexType::escaped || (zt.type == VertexType::surface && zt.light >= 0))
                       : (t > 1 && !zt.connectible()) ||
                             (s > 1 && (!light[size_t(s - 1)].connectible() ||
                                        (t > 1 && light[size_t(s - 1)].type != VertexType::surface))))
              continue;
            Contribution c = connect(paths, light, camera, s, t, aux, IVec2(x, y), si, sampled, out.splats, rays);
            if (is_black(c.L)) continue;
            if (!is_finite(c.L)) {
              ++nonfinite;
              continue;
            }
            float scale = c.weight;  // of the unweighted value: MIS weight, then the clamp
            if (cfg.clamp > 0.f) {
              float m = max_component(c.L);
              if (m > cfg.clamp) {
                scale *= cfg.clamp / m;
                c.L *= cfg.clamp / m;
              }
            }
            const int group = c.light >= 0 && !groups.empty() ? int(w.lights[size_t(c.light)].group) : -1;
            const int layer = layer_of(s, t), unweighted = unweighted_layer_of(s, t);
            if (c.splat) {
              // The splatted vertex y_{s-1} is what the camera sees: its diffuse share from the
              // lens direction to the light subpath's previous vertex.
              Color share(0.f);
              if (breakdown) share = diffuse_share(light[size_t(s - 1)].bsdf, c.dir, light[size_t(s - 1)].wo);
              const bool direct = category_of(depth) == Category::direct;
              weights.clear();
              filter_.splat_weights(c.film, W, H, weights);
              for (const auto& pw : weights) {
                out.splats.add(pw.x, pw.y, c.L * pw.weight, category_of(depth), group, layer);
                if (unweighted >= 0) out.splats.add_layer_only(pw.x, pw.y, c.unweighted * pw.weight, unweighted);
                if (breakdown) {
                  const Color d = c.L * share * pw.weight, g = c.L * pw.weight - d;
                  out.splats.add_fx(pw.x, pw.y, d, direct ? FxChannel::direct_diffuse : FxChannel::indirect_diffuse);
                  out.splats.add_fx(pw.x, pw.y, g, direct ? FxChannel::direct_specular : FxChannel::indirect_specular);
                }
              }
              continue;
            }
            if (s == 0 && camera[size_t(t - 1)].type == VertexType::escaped) {
              // Escaped: each distant light's share to its own group.
              const Vertex& e = camera[size_t(t - 1)];
              if (!groups.empty())
                for (int li : w.lights.escaped_lights())
                  groups[w.lights[size_t(li)].group] +=
                      e.beta * w.lights.escaped_Le(w.lights[size_t(li)], e.dir) * (scale * fw);
            } else if (group >= 0) {
              groups[size_t(group)] += c.L * fw;
            }
            L += c.L * fw;
            split[int(category_of(depth))] += c.L * fw;
            if (z1 && depth >= 1) {
              const Color share = t >= 3 ? walk_share : diffuse_share(z1->bsdf, z1->wo, c.dir);
              const Color d = c.L * share * fw, g = c.L * fw - d;
              (depth == 1 ? fx.direct_diffuse : fx.indirect_diffuse) += d;
              (depth == 1 ? fx.direct_specular : fx.indirect_specular) += g;
            }
            if (layer >= 0) out.splats.add_layer_only(x, y, c.L * fw, layer);
            if (unweighted >= 0) out.splats.add_layer_only(x, y, c.unweighted * fw, unweighted);
          }
        rec.L = L;
        rec.emission = split[0];
        rec.direct = split[1];
        rec.indirect = split[2];
        rec.light_groups = groups.empty() ? nullptr : groups.data();
        if (breakdown) rec.fx = &fx;
        film.add_sample(x, y, rec);
        ++out.stats.camera_samples;
      }
  ctx = CheckContext{};
  out.stats.rays += rays;
  out.stats.nonfinite += nonfinite;
}

}  // namespace

std::vector<SettingDoc> bdpt_settings() {
  return {
      {"strategies", "bool", "false",
       "also write one layer per strategy (strategy.s<S>t<T>, MIS-weighted, summing to the beauty; "
       "unweighted.s<S>t<T>, the strategy's own estimate) for the path "
       "lengths up to strategy_depth, and strategy.longer for the rest"},
      {"strategy_depth", "int", "4", "the longest path (scattering events) with layers of its own (0-16)"},
      {"light_paths", "float", "1",
       "light subpaths per camera sample, (0, 1]: below 1 a camera sample traces one with this probability "
       "(the t = 1 and joined strategies are then taken that often, and MIS weighs them so)"},
      {"connections", "float", "1",
       "the probability, (0, 1], that a camera sample with a light subpath joins the two subpaths' inner "
       "vertices (s >= 2, t >= 2; weighed by MIS as taken that often)"},
  };
}

std::unique_ptr<Integrator> make_bdpt(const scene::Params& settings) { return std::make_unique<Bdpt>(settings); }

}  // namespace nytr::integrators

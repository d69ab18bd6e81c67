#include "effector/through_specular.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include "core/error.h"
#include "effector/cached.h"
#include "effector/whitted.h"
#include "integrators/integrator.h"
#include "polatsk/pool.h"
#include "sampling/hash.h"

namespace nytr::effector {

namespace {

// Light arriving along a ray: after the effects of what it reaches, and physical.
struct Seen {
  Color eff{0.f}, phys{0.f};
};

// A surface a followed ray reaches, with what its view response scatters the ray into.
struct Surface {
  world::SurfaceInteraction si;
  pbs::ShadingPoint sp;
  SpecularLobes lobes;
  Color Le{0.f};
  bool pure = false;  // only perfect specular lobes
  RayCone next;       // the cone leaving it
};

class Follower {
 public:
  Follower(const EffectScene& scene, int max_depth, uint32_t samples, const integrators::RadianceQuery* query)
      : scene_(scene),
        world_(*scene.world),
        owned_(query ? nullptr : integrators::make_radiance_query(*scene.world)),
        query_(query ? query : owned_.get()),
        max_depth_(max_depth),
        samples_(samples) {}

  bool reach(const intersect::Ray& ray, RayCone cone, Surface* s, uint64_t& rays) const {
    ++rays;
    intersect::Hit h;
    if (!world_.intersector->intersect(ray, h)) return false;
    s->si = world_.interaction(ray, h);
    const float footprint = cone.width + cone.spread * h.t;
    s->next = RayCone{footprint, cone.spread};
    const ViewedSurface v = view_surface(world_, s->si, ray, footprint, *scene_.programs[s->si.material_id].roots[0]);
    s->sp = v.sp;
    s->lobes = specular_lobes(v.vr, -ray.d, v.sp.N, s->si.N, v.front, true);
    s->Le = v.Le;
    s->pure = s->lobes.count > 0 && !(luminance(v.vr.diffuse) > 0.f) && !(luminance(v.vr.specular) > 0.f);
    return true;
  }

  const EffectProgram& program(const Surface& s) const { return scene_.programs[s.si.material_id]; }

  // Whether the lobes from `s` reach a material with effect nodes.
  bool lobes_reach_effects(const Surface& s, int depth, uint64_t& rays) const {
    if (depth >= max_depth_) return false;
    for (int k = 0; k < s.lobes.count; ++k) {
      Surface c;
      if (!reach(world_.spawn(s.si.P, s.si.Ng, s.lobes.wi[k]), s.next, &c, rays)) continue;
      if (!program(c).nodes.empty() || lobes_reach_effects(c, depth + 1, rays)) return true;
    }
    return false;
  }

  // The sum over the lobes of `s` of weight x (what they see), effected and physical.
  Seen through_lobes(const Surface& s, int depth, uint64_t key, Vec2 film, SpecularStats& st) const {
    Seen r;
    for (int k = 0; k < s.lobes.count; ++k) {
      Seen c = seen(world_.spawn(s.si.P, s.si.Ng, s.lobes.wi[k]), s.next, depth + 1,
                    sampling::mix64(key * 3 + uint64_t(k) + 1), film, st);
      r.eff += s.lobes.weight[k] * c.eff;
      r.phys += s.lobes.weight[k] * c.phys;
    }
    return r;
  }

  Seen seen(const intersect::Ray& ray, RayCone cone, int depth, uint64_t key, Vec2 film, SpecularStats& st) const {
    Surface s;
    if (!reach(ray, cone, &s, st.rays)) {
      const Color Le = world_.lights.environment_Le(ray.d);
      return {Le, Le};
    }
    const EffectProgram& prog = program(s);
    EffectPoint pt;
    pt.sp = s.sp;
    pt.wo = -ray.d;
    pt.film = film;
    if (s.pure && depth < max_depth_) {
      // A mirror or glass seen in a mirror: what it shows, followed further.
      Seen r = through_lobes(s, depth, key, film, st);
      r.eff += s.Le;
      r.phys += s.Le;
      if (!prog.nodes.empty()) {
        LightBreakdown b;
        b.emission = s.Le;
        b.indirect_specular = r.eff - s.Le;
        r.eff = prog.evaluate(&b, pt);
      }
      return r;
    }
    // A light-integration surface: the physical part's estimate, and this material's effects on it.
    ++st.queries;
    const integrators::RadianceEstimate e =
        query_->radiance(ray.o, ray.d, cone.width, cone.spread, uint32_t(key ^ (key >> 32)), samples_);
    st.rays += e.rays;
    LightBreakdown b = breakdown_of(e);
    if (s.lobes.count > 0 && depth < max_depth_) {
      const Seen c = through_lobes(s, depth, key, film, st);
      b.indirect_specular += c.eff - c.phys;
    }
    return {prog.nodes.empty() ? b.total() : prog.evaluate(&b, pt), e.L};
  }

  static LightBreakdown breakdown_of(const integrators::RadianceEstimate& e) {
    LightBreakdown b;
    b.direct_diffuse = e.direct_diffuse;
    b.direct_specular = e.direct_specular;
    b.indirect_diffuse = e.indirect_diffuse;
    b.indirect_specular = e.indirect_specular;
    b.unshadowed_direct = e.unshadowed;
    b.albedo = e.diffuse_albedo;
    b.emission = e.emission;
    b.group_count = int(std::min(e.groups.size(), size_t(kMaxLightGroups)));
    for (int g = 0; g < b.group_count; ++g) b.group[size_t(g)] = e.groups[size_t(g)];
    return b;
  }

  // The pixel's effected light with its lobes followed, or false to leave it.
  bool pixel(const film::EffectFrame& f, const std::vector<int>& groups, int x, int y, int spp, Color* out,
             SpecularStats& st) const {
    const size_t i = size_t(y) * size_t(f.width) + size_t(x);
    const uint32_t m = f.pixels[i].material_id;
    if (m >= scene_.programs.size()) return false;
    const EffectProgram& prog = scene_.programs[m];
    const RayCone camera{world_.camera.cone_width(), world_.camera.cone_spread()};
    std::vector<Surface> primary(static_cast<size_t>(spp));
    std::vector<Vec2> film(static_cast<size_t>(spp));
    bool reaches = false;
    for (int s = 0; s < spp; ++s) {
      film[size_t(s)] = Vec2(float(x), float(y)) + sample_offset(s);
      Surface& p = primary[size_t(s)];
      if (!reach(world_.camera.generate(film[size_t(s)]), camera, &p, st.rays) || p.si.material_id != m ||
          p.lobes.count == 0)
        return false;  // a silhouette, or no specular lobe here
      reaches = reaches || lobes_reach_effects(p, 0, st.rays);
    }
    if (!reaches) return false;
    const LightBreakdown frame_b = breakdown_from_frame(f, i, groups);
    Color sum(0.f);
    for (int s = 0; s < spp; ++s) {
      const Surface& p = primary[size_t(s)];
      const uint64_t key = sampling::mix64((uint64_t(i) << 8) ^ uint64_t(s));
      const Seen c = through_lobes(p, 0, key, film[size_t(s)], st);
      LightBreakdown b = frame_b;
      if (p.pure) {
        // All its light but emission came through the lobes (lights seen in it were direct specular).
        b.direct_specular = Color(0.f);
        b.indirect_specular = c.eff;
      } else {
        b.indirect_specular += c.eff - c.phys;
      }
      EffectPoint pt;
      pt.sp = p.sp;
      pt.wo = p.sp.wo;
      pt.film = film[size_t(s)];
      sum += prog.nodes.empty() ? b.total() : prog.evaluate(&b, pt);
    }
    *out = sum / float(spp);
    ++st.pixels;
    return true;
  }

 private:
  const EffectScene& scene_;
  const world::World& world_;
  std::unique_ptr<integrators::RadianceQuery> owned_;  // path tracing, when no query was given
  const integrators::RadianceQuery* query_;            // the physical part's answer
  int max_depth_;
  uint32_t samples_;
};

struct SpecularJob {
  const EffectScene* scene = nullptr;
  const film::EffectFrame* frame = nullptr;
  std::vector<int> groups;
  int spp = 1, samples = 1, max_depth = 8;
  const integrators::RadianceQuery* query = nullptr;
};

struct BandArgs {
  polatsk::BlobId job;
  int y0, y1;
};

std::vector<uint8_t> band_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  const BandArgs a = args.as<BandArgs>();
  auto job = ctx.blobs().materialise<SpecularJob>(
      a.job, [](const polatsk::BlobStore::Bytes&) -> std::shared_ptr<const SpecularJob> {
        throw RuntimeError("effect.specular: the scene is not available in this process");
      });
  const Follower follow(*job->scene, job->max_depth, uint32_t(job->samples), job->query);
  SpecularStats st;
  std::vector<SpecularReplacement> out;
  for (int y = a.y0; y < a.y1; ++y) {
    ctx.throw_if_cancelled();
    for (int x = 0; x < job->frame->width; ++x) {
      Color L;
      if (follow.pixel(*job->frame, job->groups, x, y, job->spp, &L, st))
        out.push_back({uint32_t(size_t(y) * size_t(job->frame->width) + size_t(x)), L.r, L.g, L.b});
    }
  }
  // Result: the three counters, then the replacements.
  std::vector<uint8_t> bytes(3 * sizeof(uint64_t) + out.size() * sizeof(SpecularReplacement));
  const uint64_t counts[3] = {st.pixels, st.queries, st.rays};
  std::memcpy(bytes.data(), counts, sizeof counts);
  if (!out.empty()) std::memcpy(bytes.data() + sizeof counts, out.data(), out.size() * sizeof(SpecularReplacement));
  return bytes;
}

}  // namespace

void register_specular_tasks() {
  static const bool once = [] {
    polatsk::register_task("effect.specular", band_task);
    return true;
  }();
  (void)once;
}

std::vector<SpecularReplacement> effects_through_specular(const EffectScene& scene, const film::EffectFrame& frame,
                                                          int spp, int samples, int max_depth, int threads,
                                                          SpecularStats* stats,
                                                          const integrators::RadianceQuery* query) {
  register_specular_tasks();
  const world::World& w = *scene.world;
  auto pool = polatsk::make_pool({threads, "", nullptr});
  const std::string identity = "nytr-effect specular|" + w.desc.document.dump() + "|" + std::to_string(spp) + "|" +
                               std::to_string(samples) + "|" + std::to_string(max_depth);
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<SpecularJob>();
  job->scene = &scene;
  job->frame = &frame;
  job->groups = frame_groups(w, frame);
  job->spp = std::max(1, spp);
  job->samples = std::max(1, samples);
  job->max_depth = max_depth;
  job->query = query;
  pool->blobs().put_materialised<SpecularJob>(id, job);
  constexpr int kRows = 8;
  std::vector<BandArgs> bands;
  for (int y = 0; y < frame.height; y += kRows) bands.push_back({id, y, std::min(frame.height, y + kRows)});
  std::vector<polatsk::Task> tasks;
  for (const BandArgs& b : bands) tasks.push_back({"effect.specular", polatsk::TaskArgs::of(b), float(b.y1 - b.y0)});
  std::vector<std::vector<SpecularReplacement>> parts(bands.size());
  SpecularStats total;
  polatsk::RunStatus status = pool->run(std::move(tasks), [&](polatsk::TaskId tid, std::vector<uint8_t> r) {
    uint64_t counts[3];
    if (r.size() < sizeof counts || (r.size() - sizeof counts) % sizeof(SpecularReplacement) != 0)
      throw RuntimeError("effect.specular: malformed result");
    std::memcpy(counts, r.data(), sizeof counts);
    total.pixels += counts[0];
    total.queries += counts[1];
    total.rays += counts[2];
    parts[tid].resize((r.size() - sizeof counts) / sizeof(SpecularReplacement));
    if (!parts[tid].empty()) std::memcpy(parts[tid].data(), r.data() + sizeof counts, r.size() - sizeof counts);
  });
  if (status == polatsk::RunStatus::cancelled) throw polatsk::Cancelled();
  std::vector<SpecularReplacement> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  if (stats) *stats = total;
  return out;
}

}  // namespace nytr::effector

#include "integrators/bdpt/paths.h"

#include <algorithm>
#include <memory>
#include <type_traits>

#include "integrators/primary_hit.h"
#include "sampling/warps.h"

namespace nytr::integrators::bdpt {

namespace {

// The spread of the ray cone after a rough bounce (as the path tracer's kRoughSpread).
constexpr float kRoughSpread = 0.1f;

}  // namespace

float Paths::pdf_camera(const Vertex& next) const {
  const world::Camera& c = w_.camera;
  intersect::Ray r;
  if (c.orthographic) {
    if (next.type == VertexType::escaped) return 0.f;
    float depth = glm::dot(next.p - c.position, c.forward);
    r.o = next.p - c.forward * depth;
    r.d = c.forward;
    float pp, pd;
    c.pdf_We(r, &pp, &pd);
    // A delta in direction: the plane's area density projected onto the vertex.
    return next.has_surface_normal() ? pp * std::abs(glm::dot(next.ng, c.forward)) : pp;
  }
  r.o = c.position;
  r.d = next.type == VertexType::escaped ? next.dir : glm::normalize(next.p - c.position);
  float pp, pd;
  c.pdf_We(r, &pp, &pd);
  Vertex cam;
  cam.type = VertexType::camera;
  cam.p = c.position;
  return convert(pd, cam, next);
}

float Paths::pdf_light(const Vertex& v, const Vertex& next, bool next_delta) const {
  const lights::LightSet& ls = w_.lights;
  if (v.type == VertexType::escaped || (v.type == VertexType::light && v.distant)) {
    // The disk of the distant lights: its area density, projected.
    const float r = ls.scene_radius();
    float pdf = 1.f / (kPi * r * r);
    Vec3 d = v.type == VertexType::escaped ? -v.dir : v.dir;  // the direction light travels
    return next.has_surface_normal() ? pdf * std::abs(glm::dot(next.ng, d)) : pdf;
  }
  if (v.light < 0) return 0.f;
  const Vec3 d = toward(v, next);
  float pp = 0.f, pd = 0.f;
  ls.pdf_Le(ls[size_t(v.light)], v.p, v.ng, d, &pp, &pd);
  return convert(pd, v, next, next_delta);
}

float Paths::pdf_light_origin(const Vertex& v) const {
  const lights::LightSet& ls = w_.lights;
  if (v.type == VertexType::escaped || (v.type == VertexType::light && v.distant)) {
    const Vec3 travel = v.type == VertexType::escaped ? -v.dir : v.dir;
    if (v.type == VertexType::light && v.delta_light) return ls.choice_pmf(v.light);
    float sum = 0.f;
    for (int li : ls.escaped_lights()) {
      float pp = 0.f, pd = 0.f;
      ls.pdf_Le(ls[size_t(li)], v.p, travel, travel, &pp, &pd);
      sum += ls.choice_pmf(li) * pd;
    }
    return sum;
  }
  if (v.light < 0) return 0.f;
  float pp = 0.f, pd = 0.f;
  ls.pdf_Le(ls[size_t(v.light)], v.p, v.ng, v.ng, &pp, &pd);
  return ls.choice_pmf(v.light) * pp;
}

float Paths::pdf(const Vertex& cur, const Vertex* prev, const Vertex& next, bool next_delta) const {
  if (cur.type == VertexType::light || cur.type == VertexType::escaped) return pdf_light(cur, next, next_delta);
  if (cur.type == VertexType::camera) return pdf_camera(next);
  if (!cur.has_bsdf) return 0.f;
  const Vec3 wn = toward(cur, next);
  const Vec3 wp = prev ? toward(cur, *prev) : cur.wo;
  return convert(cur.bsdf.pdf(wp, wn), cur, next, next_delta);
}

Color Paths::f(const Vertex& v, const Vec3& wi, pbs::TransportMode mode, float* pdf) const {
  if (pdf) *pdf = 0.f;
  if (v.type != VertexType::surface || !v.has_bsdf) return Color(0.f);
  Color f = pdf ? v.bsdf.f_pdf(v.wo, wi, pdf, mode) : v.bsdf.f(v.wo, wi, mode);
  if (mode == pbs::TransportMode::importance) {
    // Veach §5.3: the adjoint of shading normals, |wo·ns| |wi·ng| / (|wo·ng| |wi·ns|).
    float num = std::abs(glm::dot(v.wo, v.ns)) * std::abs(glm::dot(wi, v.ng));
    float den = std::abs(glm::dot(v.wo, v.ng)) * std::abs(glm::dot(wi, v.ns));
    if (!(den > 0.f)) return Color(0.f);
    f *= num / den;
  }
  return f;
}

Color Paths::Le(const Vertex& v, const Vec3& dir) const {
  const lights::LightSet& ls = w_.lights;
  if (v.type != VertexType::light || v.light < 0) return Color(0.f);
  const lights::Light& l = ls[size_t(v.light)];
  switch (l.type) {
    case lights::LightType::point:
      return l.intensity;
    case lights::LightType::spot: {
      float c = glm::dot(dir, l.axis);
      if (c <= l.cos_outer) return Color(0.f);
      if (c >= l.cos_inner) return l.intensity;
      float t = (c - l.cos_outer) / (l.cos_inner - l.cos_outer);
      return l.intensity * (t * t * (3.f - 2.f * t));
    }
    case lights::LightType::triangle: {
      float c = glm::dot(dir, l.normal);
      bool front = c > 0.f;
      if (!front && !l.two_sided) return Color(0.f);
      if (l.constant_emission) return front ? l.emission_front : l.emission_back;
      pbs::ShadingPoint sp;
      sp.P = v.p;
      sp.N = l.normal;
      sp.uv = v.uv;
      sp.object_id = l.object_id;
      return l.material->emission(sp, front);
    }
    default:
      return Color(0.f);
  }
}

bool Paths::visible(const Vertex& a, const Vertex& b, uint64_t& rays) const {
  ++rays;
  // From the surface end (offset along its ng), towards the other; spawn_to stops short of a point
  // at the given distance, as the path tracer's shadow rays to light points.
  const Vertex& from = a.type == VertexType::surface ? a : b;
  const Vertex& to = a.type == VertexType::surface ? b : a;
  const Vec3 d = toward(from, to);
  const bool far = to.type == VertexType::escaped || (to.type == VertexType::light && to.distant);
  const float dist = far ? kInfinity : glm::length(to.p - from.p);
  if (!(dist > 0.f)) return false;
  if (from.type == VertexType::surface) return !w_.intersector->occluded(w_.spawn_to(from.p, from.ng, d, dist));
  intersect::Ray r;
  r.o = from.p;
  r.d = d;
  r.tmin = 0.f;
  r.tmax = dist * (1.f - 1e-4f);
  return !w_.intersector->occluded(r);
}

[[gnu::flatten]] void Paths::walk(intersect::Ray ray, Color beta, float pdf, sampling::Sampler& sampler,
                                  const WalkSettings& ws, std::vector<Vertex>& path, film::SampleRecord* rec,
                                  uint64_t& rays, const intersect::Hit* first, bool first_found) const {
  const bool importance = ws.mode == pbs::TransportMode::importance;
  const float beta0 = max_component(beta);
  const float inv_beta0 = beta0 > 0.f ? 1.f / beta0 : 1.f;
  float cone_width = ws.cone_width, cone_spread = ws.cone_spread;
  float eta_scale = 1.f;
  const std::vector<int>& escaped = w_.lights.escaped_lights();
  while (int(path.size()) < ws.max_vertices) {
    const int bounce = int(path.size()) - 1;  // scattering events before this vertex
    intersect::Hit hit;
    ++rays;
    const bool found = first ? (hit = *first, first_found) : w_.intersector->intersect(ray, hit);
    first = nullptr;
    if (!found) {
      if (!importance && !escaped.empty()) {
        path.emplace_back();
        Vertex& v = path.back();
        v.type = VertexType::escaped;
        v.distant = true;
        v.dir = ray.d;
        v.p = ray.o + ray.d * (2.f * w_.lights.scene_radius() + glm::length(ray.o - w_.lights.scene_center()));
        v.beta = beta;
        v.pdf_fwd = v.pdf_fwd_psa = pdf;
        for (int li : escaped) v.Le += w_.lights.escaped_Le(w_.lights[size_t(li)], ray.d);
      }
      return;
    }
    path.emplace_back();
    Vertex& v = path.back();
    const Vertex& from = path[path.size() - 2];
    v.type = VertexType::surface;
    v.si = w_.interaction(ray, hit);
    v.p = v.si.P;
    v.ng = v.si.Ng;
    v.ns = v.si.N;
    v.wo = -ray.d;
    v.beta = beta;
    v.pdf_fwd = convert(pdf, from, v);
    const pbs::CompiledMaterial& mat = *v.si.material;
    const float footprint = cone_width + cone_spread * hit.t;
    pbs::ShadingPoint sp;
    pbs::CompiledMaterial::Registers regs;
    if (mat.reads_shading_point()) {
      sp = w_.shading_point(v.si, ray, footprint);
      mat.eval_textures(sp, regs);
    }
    if (v.si.light >= 0 && !importance) {
      v.light = v.si.light;
      v.Le = mat.emission(regs, glm::dot(v.wo, v.si.Ng) > 0.f);
    }
    // Built in place: the vertex is in the path already (a BSDF is half a kilobyte).
    static_assert(std::is_trivially_destructible_v<pbs::BSDF>);
    std::construct_at(&v.bsdf, Frame(v.si.N), v.si.Ng);
    mat.build_bsdf(sp, regs, v.bsdf);
    v.has_bsdf = v.bsdf.lobe_count() > 0;
    v.ns = v.bsdf.frame().n;
    if (rec && bounce == 0) {
      record_primary_hit(w_, v.si, *rec);
      rec->albedo = v.bsdf.albedo();
    }
    if (!v.has_bsdf || int(path.size()) >= ws.max_vertices) return;

    Vertex& cur = path.back();
    // A lone Lambert lobe ignores the lobe-choice number (as the path tracer): not computed.
    const bool needs_uc = cur.bsdf.lobe_count() > 1 || (cur.bsdf.flags() & (pbs::kGlossy | pbs::kSpecular));
    float uc = needs_uc ? sampler.get_1d() : (sampler.skip(1), 0.5f);
    Vec2 u = sampler.get_2d();
    auto bs = cur.bsdf.sample(cur.wo, uc, u, ws.mode);
    if (!bs || is_black(bs->weight)) return;
    float pdf_rev = cur.bsdf.pdf(bs->wi, cur.wo);
    float pdf_fwd = bs->pdf;
    if (bs->is_specular()) {
      cur.delta = true;
      // The step into a vertex left by a delta lobe counts in projected solid angle (mis_weight).
      cur.pdf_fwd_psa = convert(pdf, path[path.size() - 2], cur, true);
      pdf_fwd = pdf_rev = 0.f;
    }
    beta *= bs->weight;
    if (importance) {
      float num = std::abs(glm::dot(cur.wo, cur.ns)) * std::abs(glm::dot(bs->wi, cur.ng));
      float den = std::abs(glm::dot(cur.wo, cur.ng)) * std::abs(glm::dot(bs->wi, cur.ns));
      if (!(den > 0.f)) return;
      beta *= num / den;
    }
    Vertex& prev = path[path.size() - 2];
    prev.pdf_rev = convert(pdf_rev, cur, prev, prev.delta);
    if (bs->flags & pbs::kTransmission) eta_scale *= sqr(bs->eta);
    cone_width = footprint;
    if (!bs->is_specular()) cone_spread = std::max(cone_spread, kRoughSpread);
    ray = w_.spawn(cur.p, cur.ng, bs->wi);
    pdf = pdf_fwd;
    // Russian roulette as the path tracer's (survival the square root of the throughput), on the
    // throughput relative to the subpath's start: a light subpath starts with the light's flux over
    // its choice probability (thousands of watts on the Cornell box), which compared with 1 kept
    // every light subpath going until the product of its albedos had fallen below 1 / flux.
    const float rr = max_component(beta * (importance ? 1.f : eta_scale)) * inv_beta0;
    if (bounce + 1 >= ws.rr_depth && rr < 1.f) {
      const float survive = std::sqrt(rr);
      if (sampler.get_1d() >= survive) return;
      beta *= 1.f / survive;
    } else {
      sampler.skip(1);
    }
    if (!is_finite(beta)) return;
  }
}

int Paths::camera_subpath(const intersect::Ray& ray, sampling::Sampler& sampler, const WalkSettings& ws,
                          std::vector<Vertex>& path, film::SampleRecord* rec, uint64_t& rays,
                          const intersect::Hit* first, bool first_found) const {
  path.clear();
  if (ws.max_vertices <= 0) return 0;
  Vertex c;
  c.type = VertexType::camera;
  c.p = ray.o;
  c.ng = c.ns = w_.camera.forward;
  c.beta = Color(1.f);
  float pp = 0.f, pd = 0.f;
  w_.camera.pdf_We(ray, &pp, &pd);
  c.pdf_fwd = pp;
  path.push_back(c);
  walk(ray, Color(1.f), pd, sampler, ws, path, rec, rays, first, first_found);
  // The walk converted the perspective camera's direction density to z1's area density already;
  // an orthographic camera's is a density on its image plane, which pdf_camera projects.
  if (path.size() > 1 && w_.camera.orthographic) path[1].pdf_fwd = pdf_camera(path[1]);
  return int(path.size());
}

int Paths::light_subpath(sampling::Sampler& sampler, const WalkSettings& ws, std::vector<Vertex>& path,
                         uint64_t& rays) const {
  path.clear();
  const lights::LightSet& ls = w_.lights;
  float u_choose = sampler.get_1d();
  Vec2 u_pos = sampler.get_2d(), u_dir = sampler.get_2d();
  if (ws.max_vertices <= 0 || ls.size() == 0) return 0;
  float pmf = 0.f;
  int li = ls.choose(u_choose, &pmf);
  if (li < 0 || !(pmf > 0.f)) return 0;
  auto e = ls.sample_Le(ls[size_t(li)], u_pos, u_dir);
  if (!e || !(e->pdf_pos > 0.f) || !(e->pdf_dir > 0.f) || is_black(e->Le)) return 0;
  const lights::Light& l = ls[size_t(li)];
  Vertex y;
  y.type = VertexType::light;
  y.light = li;
  y.p = e->p;
  y.ng = y.ns = e->n;
  y.dir = e->dir;
  y.uv = e->uv;
  y.distant = l.type == lights::LightType::directional || l.is_environment();
  y.delta_light = e->delta_pos || e->delta_dir;
  y.beta = e->Le;
  y.pdf_fwd = y.distant ? pdf_light_origin(y) : pmf * e->pdf_pos;
  path.push_back(y);
  const float cos = glm::dot(e->n, e->n) == 0.f ? 1.f : std::abs(glm::dot(e->n, e->dir));
  const Color beta = e->Le * (cos / (pmf * e->pdf_pos * e->pdf_dir));
  intersect::Ray ray;
  if (y.distant) {
    ray.o = e->p;
  } else if (glm::dot(e->n, e->n) > 0.f) {
    ray = w_.spawn(e->p, e->n, e->dir);
  } else {
    ray.o = e->p;
  }
  ray.d = e->dir;
  walk(ray, beta, e->pdf_dir, sampler, ws, path, nullptr, rays);
  if (y.distant && path.size() > 1) {
    // The first hit's density is the disk's (its direction was the origin's).
    path[1].pdf_fwd = e->pdf_pos * (path[1].has_surface_normal() ? std::abs(glm::dot(path[1].ng, e->dir)) : 1.f);
    path[1].pdf_fwd_psa = path[1].pdf_fwd;
  }
  return int(path.size());
}

namespace {

// The power heuristic's ratio of densities squared; a density of 0 (a delta vertex's) counts as 1.
inline float remap(float f) { return f != 0.f ? f * f : 1.f; }
// A vertex's forward density as the ratios read it: a vertex left by a delta lobe (not the join
// itself) in projected solid angle (see paths.h).
inline float fwd_of(const Vertex& v, bool delta) { return delta ? v.pdf_fwd_psa : v.pdf_fwd; }

}  // namespace

void accumulate_mis_sums(std::vector<Vertex>& path, bool camera_side, const StrategyCounts& counts) {
  const bool counted = !counts.all_one();
  // The counts of the strategies a prefix holds: camera side, (s' >= 3, t' = k), taken light_paths
  // times when t' = 1 and light_paths * connections times otherwise; light side, (s' = k, t' >= 4),
  // once for s' <= 1 and light_paths * connections times otherwise (StrategyCounts::of).
  const float joined = counts.light_paths * counts.connections;
  float sum = 0.f;
  for (size_t k = camera_side ? 1 : 0; k < path.size(); ++k) {
    Vertex& v = path[k];
    const bool before_delta = k > 0 ? path[k - 1].delta : v.delta_light;
    float n = 1.f;
    if (counted) n = camera_side ? (k == 1 ? counts.light_paths : joined) : (k <= 1 ? 1.f : joined);
    const float term = v.delta || before_delta ? 0.f : n * n;
    sum = remap(v.pdf_rev) / remap(fwd_of(v, v.delta)) * (term + sum);
    v.mis_sum = sum;
  }
  if (camera_side && !path.empty()) path[0].mis_sum = 0.f;
}

float mis_weight(const Paths& paths, const std::vector<Vertex>& light, const std::vector<Vertex>& camera,
                 const Vertex* sampled, int s, int t, const StrategyCounts& counts, float pdf_at_pt, float pdf_at_qs) {
  // Paths of no scattering come from s = 0 alone: (1, 1), a light point joined to the camera, is not
  // a strategy (as in pbrt-v3), so a light seen directly is the camera subpath's.
  if (s + t == 2) return 1.f;
  const Vertex* qs = s == 1 && sampled ? sampled : (s > 0 ? &light[size_t(s - 1)] : nullptr);
  const Vertex* pt = t == 1 && sampled ? sampled : (t > 0 ? &camera[size_t(t - 1)] : nullptr);
  const Vertex* qs_prev = s > 1 ? &light[size_t(s - 2)] : nullptr;
  const Vertex* pt_prev = t > 1 ? &camera[size_t(t - 2)] : nullptr;
  const bool counted = !counts.all_one();
  auto n2 = [&](int ss, int tt) {
    const float n = counted ? counts.of(ss, tt) : 1.f;
    return n * n;
  };

  // Camera side: strategies (s + t - i, i) for i = t - 1 down to 1. The two vertices at the join
  // take the reverse densities the other side gives them; the rest is camera[t - 3].mis_sum.
  float cam_sum = 0.f;
  if (t >= 2) {
    float inner = 0.f;  // the terms i <= t - 2, before the ratio of z_{t-1}
    if (t >= 3) {
      // z_{t-2}'s reverse density: sampled from z_{t-1}, reached from the other side's end.
      const float rev =
          s > 0 ? paths.pdf(*pt, qs, *pt_prev, pt_prev->delta) : paths.pdf_light(*pt, *pt_prev, pt_prev->delta);
      const bool valid = !(pt_prev->delta || camera[size_t(t - 3)].delta);
      inner = remap(rev) / remap(fwd_of(*pt_prev, pt_prev->delta)) *
              ((valid ? n2(s + 2, t - 2) : 0.f) + camera[size_t(t - 3)].mis_sum);
    }
    // z_{t-1}'s reverse density: the other side's end sampling it (s = 0: the light choosing it).
    const float rev = s == 0           ? paths.pdf_light_origin(*pt)
                      : pdf_at_qs >= 0 ? paths.convert(pdf_at_qs, *qs, *pt)
                                       : paths.pdf(*qs, qs_prev, *pt);
    // (1, 1) is not a strategy.
    const bool valid = !pt_prev->delta && !(s == 0 && t == 2);
    cam_sum = remap(rev) / remap(pt->pdf_fwd) * ((valid ? n2(s + 1, t - 1) : 0.f) + inner);
  }

  // Light side: strategies (i, s + t - i) for i = s - 1 down to 0, the same way.
  float light_sum = 0.f;
  if (s >= 1) {
    // The light end: a delta light cannot be hit by a camera subpath (s = 0).
    const bool end_delta = (s == 1 ? qs : &light[0])->delta_light;
    float inner = 0.f;
    if (s >= 2) {
      const float rev = paths.pdf(*qs, pt, *qs_prev, qs_prev->delta);
      const bool before_delta = s >= 3 ? light[size_t(s - 3)].delta : end_delta;
      const bool valid = !(qs_prev->delta || before_delta);
      inner = remap(rev) / remap(fwd_of(*qs_prev, qs_prev->delta)) *
              ((valid ? n2(s - 2, t + 2) : 0.f) + (s >= 3 ? light[size_t(s - 3)].mis_sum : 0.f));
    }
    const float rev = pdf_at_pt >= 0 ? paths.convert(pdf_at_pt, *pt, *qs) : paths.pdf(*pt, pt_prev, *qs);
    const bool valid = !(s >= 2 ? qs_prev->delta : end_delta);
    light_sum = remap(rev) / remap(qs->pdf_fwd) * ((valid ? n2(s - 1, t + 1) : 0.f) + inner);
  }
  const float sum = cam_sum + light_sum;
  return 1.f / (1.f + (counted ? sum / n2(s, t) : sum));
}

}  // namespace nytr::integrators::bdpt

#include "effector/whitted.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace nytr::effector {

WhittedTracer::WhittedTracer(const world::World& w, const std::vector<EffectProgram>& programs, WhittedSettings s)
    : world_(w), programs_(programs), settings_(s) {
  groups_ = std::min(int(w.light_group_names.size()), kMaxLightGroups);
  int env = w.lights.environment_index();
  if (env >= 0) {
    const lights::Light& l = w.lights[size_t(env)];
    ambient_ = l.type == lights::LightType::image_environment ? l.env->average() : l.radiance;
    env_group_ = int(l.group);
  }
}

void WhittedTracer::add_to_groups(LightBreakdown& b, const Color& c, const LightBreakdown& from) const {
  if (groups_ == 0) return;
  float total = 0.f;
  for (int g = 0; g < from.group_count; ++g) total += luminance(from.group[size_t(g)]);
  if (!(total > 0.f)) {
    b.group[0] += c;
    return;
  }
  for (int g = 0; g < from.group_count; ++g) b.group[size_t(g)] += c * (luminance(from.group[size_t(g)]) / total);
}

LightBreakdown WhittedTracer::shade(const world::SurfaceInteraction& si, const intersect::Ray& ray, float footprint,
                                    RayCone cone, const pbs::CompiledMaterial& m, Vec2 film, int depth,
                                    pbs::ShadingPoint* sp_out, uint64_t& rays) const {
  LightBreakdown b;
  b.group_count = groups_;
  const Vec3 wo = -ray.d;
  const ViewedSurface view = view_surface(world_, si, ray, footprint, m);
  const bool front = view.front;
  const Vec3 Ng = view.Ng, N = view.sp.N;
  const pbs::ViewResponse& vr = view.vr;
  *sp_out = view.sp;
  b.albedo = vr.diffuse;
  auto to_group = [&](int g, const Color& c) {
    if (g >= 0 && g < groups_) b.group[size_t(g)] += c;
  };

  const Color Le = view.Le;
  b.emission = Le;
  if (si.light >= 0)
    to_group(int(world_.lights[size_t(si.light)].group), Le);
  else
    to_group(0, Le);

  const bool diffuse = luminance(vr.diffuse) > 0.f, glossy = luminance(vr.specular) > 0.f;
  if (diffuse || glossy) {
    const Vec3 mirror_dir = pbs::reflect(wo, N);
    for (size_t i = 0; i < world_.lights.size(); ++i) {
      const lights::Light& l = world_.lights[i];
      Vec3 wi;
      float dist;
      Color E_normal;  // irradiance on a surface facing the light
      switch (l.type) {
        case lights::LightType::point:
        case lights::LightType::spot: {
          auto s = world_.lights.sample_Li(l, si.P, Vec2(0.5f));
          if (!s) continue;
          wi = s->wi;
          dist = s->dist;
          E_normal = s->L;
          break;
        }
        case lights::LightType::directional:
          wi = l.axis;
          dist = kInfinity;
          E_normal = l.irradiance;
          break;
        case lights::LightType::triangle: {
          Vec3 c = (l.v0 + l.v1 + l.v2) / 3.f, d = c - si.P;
          dist = glm::length(d);
          if (!(dist > 0.f)) continue;
          wi = d / dist;
          float cos_l = -glm::dot(wi, l.normal);
          bool light_front = cos_l > 0.f;
          if (!light_front && !l.two_sided) continue;
          Color Le_l;
          if (l.constant_emission) {
            Le_l = light_front ? l.emission_front : l.emission_back;
          } else {
            pbs::ShadingPoint lp{c, light_front ? l.normal : -l.normal, (l.uv0 + l.uv1 + l.uv2) / 3.f, l.object_id};
            Le_l = l.material->emission(lp, light_front);
          }
          E_normal = Le_l * (l.area * std::abs(cos_l) / (dist * dist));
          break;
        }
        default:
          continue;  // environments: the ambient term
      }
      float cos_i = glm::dot(N, wi);
      if (cos_i <= 0.f || glm::dot(Ng, wi) <= 0.f) continue;
      Color E = E_normal * cos_i;
      Color fd = vr.diffuse * kInvPi * E, fs(0.f);
      if (glossy) {
        float ca = std::max(0.f, glm::dot(wi, mirror_dir));
        fs = vr.specular * ((vr.exponent + 2.f) * kInv2Pi * std::pow(ca, vr.exponent)) * E;
      }
      b.unshadowed_direct += fd + fs;
      ++rays;
      if (world_.intersector->occluded(world_.spawn_to(si.P, si.Ng, wi, dist))) continue;
      b.direct_diffuse += fd;
      b.direct_specular += fs;
      to_group(int(l.group), fd + fs);
    }
    Color amb = vr.diffuse * ambient_;
    b.indirect_diffuse += amb;
    to_group(env_group_, amb);
  }

  if (depth >= settings_.max_depth) return b;
  const SpecularLobes lobes = specular_lobes(vr, wo, N, si.N, front, false);
  for (int k = 0; k < lobes.count; ++k) {
    LightBreakdown sub;
    bool h;
    world::SurfaceInteraction s2;
    Color c =
        trace(world_.spawn(si.P, si.Ng, lobes.wi[k]), cone, film, depth + 1, &sub, &h, &s2, rays) * lobes.weight[k];
    b.indirect_specular += c;
    add_to_groups(b, c, sub);
  }
  return b;
}

ViewedSurface view_surface(const world::World& world, const world::SurfaceInteraction& si, const intersect::Ray& ray,
                           float footprint, const pbs::CompiledMaterial& m) {
  ViewedSurface v;
  v.front = glm::dot(-ray.d, si.Ng) > 0.f;
  v.Ng = v.front ? si.Ng : -si.Ng;
  v.sp = world.shading_point(si, ray, footprint);
  pbs::CompiledMaterial::Registers regs;
  m.eval_textures(v.sp, regs);
  // The frame turned to the viewer: path A shades both faces alike.
  pbs::BSDF bsdf(Frame(v.front ? si.N : -si.N), v.Ng);
  m.build_bsdf(v.sp, regs, bsdf);
  v.sp.N = bsdf.frame().n;
  v.vr = bsdf.view_response();
  v.Le = m.emission(regs, v.front);
  return v;
}

SpecularLobes specular_lobes(const pbs::ViewResponse& vr, const Vec3& wo, const Vec3& N, const Vec3& N_surface,
                             bool front, bool radiance_scaling) {
  Color refl = vr.reflection, trans(0.f);
  Vec3 wt(0.f);
  if (luminance(vr.transmission) > 0.f) {
    // Fresnel at the actual angle (the view response holds the normal-incidence value).
    float F = pbs::fresnel_dielectric(glm::dot(wo, N_surface), vr.ior);
    float F0 = pbs::fresnel_dielectric(1.f, vr.ior);
    float eta = front ? vr.ior : 1.f / vr.ior;
    wt = glm::refract(-wo, N, 1.f / eta);
    if (glm::dot(wt, wt) == 0.f) F = 1.f;  // total internal reflection
    refl = F0 > 0.f ? vr.reflection * (F / F0) : vr.reflection;
    if (F0 <= 0.f || luminance(vr.reflection) <= 0.f) refl = Color(F);
    trans = vr.transmission * (1.f - F);
    if (radiance_scaling) trans /= eta * eta;
  }
  SpecularLobes out;
  if (luminance(refl) > 0.f) {
    out.wi[out.count] = pbs::reflect(wo, N);
    out.weight[out.count++] = refl;
  }
  if (luminance(trans) > 0.f) {
    out.wi[out.count] = glm::normalize(wt);
    out.weight[out.count++] = trans;
  }
  return out;
}

Color WhittedTracer::trace(const intersect::Ray& ray, RayCone cone, Vec2 film, int depth, LightBreakdown* light,
                           bool* hit, world::SurfaceInteraction* si_out, uint64_t& rays) const {
  ++rays;
  intersect::Hit h;
  if (!world_.intersector->intersect(ray, h)) {
    *hit = false;
    *light = LightBreakdown();
    light->group_count = groups_;
    Color Le = world_.lights.environment_Le(ray.d);
    light->emission = Le;
    if (env_group_ >= 0 && env_group_ < groups_) light->group[size_t(env_group_)] = Le;
    return Le;
  }
  *hit = true;
  world::SurfaceInteraction si = world_.interaction(ray, h);
  *si_out = si;
  const float footprint = cone.width + cone.spread * h.t;
  const RayCone next{footprint, cone.spread};
  const EffectProgram& prog = programs_[si.material_id];
  std::array<LightBreakdown, EffectProgram::kMaxRoots> parts;
  EffectPoint pt;
  for (size_t r = 0; r < prog.roots.size(); ++r)
    parts[r] = shade(si, ray, footprint, next, *prog.roots[r], film, depth, &pt.sp, rays);
  *light = parts[0];
  if (prog.nodes.empty()) return parts[0].total();
  pt.wo = -ray.d;
  pt.film = film;
  return prog.evaluate(parts.data(), pt);
}

}  // namespace nytr::effector

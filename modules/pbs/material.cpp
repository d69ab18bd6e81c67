#include "pbs/material.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "pbs/graph.h"

namespace nytr::pbs {

bool CompiledMaterial::has_emission() const {
  for (const ClosureTerm& t : terms)
    if (t.kind == ClosureTerm::Kind::emission) return true;
  return false;
}

bool CompiledMaterial::has_bsdf() const {
  for (const ClosureTerm& t : terms)
    if (t.kind != ClosureTerm::Kind::emission) return true;
  return false;
}

bool CompiledMaterial::emission_two_sided() const {
  for (const ClosureTerm& t : terms)
    if (t.kind == ClosureTerm::Kind::emission && t.two_sided) return true;
  return false;
}

bool CompiledMaterial::has_textured_emission() const {
  for (const ClosureTerm& t : terms) {
    if (t.kind != ClosureTerm::Kind::emission) continue;
    if (!t.color.is_constant() || !t.scalar.is_constant()) return true;
    for (const WeightFactor& f : t.factors)
      if (!f.slot.is_constant()) return true;
  }
  return false;
}

Color CompiledMaterial::term_weight(const ClosureTerm& t, const Registers& regs) const {
  Color w = t.weight;
  for (const WeightFactor& f : t.factors) {
    float k = std::clamp(TextureProgram::get(f.slot, regs).r, 0.f, 1.f);
    w *= f.one_minus ? 1.f - k : k;
  }
  return w;
}

namespace {

Color clamp01(const Color& c) { return glm::clamp(c, Color(0.f), Color(1.f)); }
Color non_negative(const Color& c) { return glm::max(c, Color(0.f)); }

// Keeps the mirror direction of wo about n above the geometric surface (the idea of Cycles'
// ensure_valid_reflection, solved here by bisection towards ng): otherwise a tilted normal would
// reflect light from below the horizon and leak it through the surface.
Vec3 keep_reflection_above(const Vec3& n, const Vec3& ng, const Vec3& wo) {
  auto ok = [&](const Vec3& m) { return glm::dot(reflect(wo, m), ng) >= 0.01f * std::abs(glm::dot(wo, ng)); };
  if (ok(n)) return n;
  float lo = 0.f, hi = 1.f;  // blend factor towards ng: hi is known to work (reflection about ng)
  for (int i = 0; i < 12; ++i) {
    float mid = 0.5f * (lo + hi);
    if (ok(glm::normalize(n * (1.f - mid) + ng * mid)))
      hi = mid;
    else
      lo = mid;
  }
  return glm::normalize(n * (1.f - hi) + ng * hi);
}

}  // namespace

Vec3 CompiledMaterial::shading_normal(const ShadingPoint& sp, const Registers& regs, const Vec3& ng_in) const {
  if (normal.kind == NormalPerturbation::Kind::none) return sp.N;
  Vec3 ng = glm::dot(ng_in, sp.wo) < 0.f ? -ng_in : ng_in;
  Vec3 n_base = glm::dot(sp.N, ng) < 0.f ? -sp.N : sp.N;
  Vec3 n = n_base;
  if (normal.kind == NormalPerturbation::Kind::normal_map) {
    // Tangent space: x along dP/du, y along dP/dv (handedness from the uv layout), z the normal.
    Frame f = glm::dot(sp.dpdu, sp.dpdu) > 0.f ? Frame(n_base, sp.dpdu) : Frame(n_base);
    if (glm::dot(f.t, sp.dpdv) < 0.f) f.t = -f.t;
    Color c = TextureProgram::get(normal.input, regs);
    float k = std::max(0.f, TextureProgram::get(normal.strength, regs).r);
    Vec3 t(2.f * c.r - 1.f, 2.f * c.g - 1.f, std::max(0.f, 2.f * c.b - 1.f));
    t.x *= k;
    t.y *= k;
    float l = glm::length(t);
    n = l > 1e-6f ? glm::normalize(f.to_world(t / l)) : n_base;
  } else {
    // Bump: the height h displaces the surface along N; finite differences of h over a step of the
    // ray footprint (or 1e-3 in uv) give the tilted tangents (Blinn 1978; pbrt-v4's BumpMap).
    if (glm::dot(sp.dpdu, sp.dpdu) > 0.f && glm::dot(sp.dpdv, sp.dpdv) > 0.f) {
      float du = 0.5f * (std::abs(sp.duv_dx.x) + std::abs(sp.duv_dy.x));
      float dv = 0.5f * (std::abs(sp.duv_dx.y) + std::abs(sp.duv_dy.y));
      if (!(du > 1e-6f)) du = 1e-3f;
      if (!(dv > 1e-6f)) dv = 1e-3f;
      float k = TextureProgram::get(normal.strength, regs).r;
      float h = TextureProgram::get(normal.input, regs).r * k;
      // The height one step along u (axis 0) or v (axis 1).
      auto height_after = [&](int axis, float step) {
        ShadingPoint s = sp;
        s.uv[axis] += step;
        const Vec3 dp = (axis == 0 ? sp.dpdu : sp.dpdv) * step;
        s.P += dp;
        s.P_object += dp;
        Registers shifted;
        program.run(s, shifted);
        return TextureProgram::get(normal.input, shifted).r * k;
      };
      float hu = height_after(0, du), hv = height_after(1, dv);
      Vec3 dpdu = sp.dpdu + n_base * ((hu - h) / du);
      Vec3 dpdv = sp.dpdv + n_base * ((hv - h) / dv);
      Vec3 m = glm::cross(dpdu, dpdv);
      float l = glm::length(m);
      if (l > 0.f && std::isfinite(l)) {
        m /= l;
        n = glm::dot(m, n_base) < 0.f ? -m : m;
      }
    }
  }
  return keep_reflection_above(n, ng, sp.wo);
}

void CompiledMaterial::build_bsdf(const ShadingPoint& sp, BSDF& bsdf) const {
  Registers regs;
  eval_textures(sp, regs);
  build_bsdf(sp, regs, bsdf);
}

void CompiledMaterial::build_bsdf(const ShadingPoint& sp, const Registers& regs, BSDF& bsdf) const {
  if (normal.kind != NormalPerturbation::Kind::none) {
    Vec3 n = shading_normal(sp, regs, bsdf.geometric_normal());
    if (glm::dot(n, bsdf.frame().n) < 0.f) n = -n;  // keep the caller's orientation
    bsdf.set_frame(glm::dot(sp.dpdu, sp.dpdu) > 0.f ? Frame(n, sp.dpdu) : Frame(n));
  }
  if (constant_) {
    for (const auto& [lobe, w] : constant_lobes_) bsdf.add(lobe, w);
    return;
  }
  lobes(regs, [&](const Lobe& lobe, const Color& w) { bsdf.add(lobe, w); });
}

template <class Sink>
void CompiledMaterial::lobes(const Registers& regs, Sink&& sink) const {
  auto get = [&](const TexSlot& s) { return TextureProgram::get(s, regs); };
  for (const ClosureTerm& t : terms) {
    if (t.kind == ClosureTerm::Kind::emission) continue;
    Color w = term_weight(t, regs);
    Lobe lobe;
    Color c = clamp01(get(t.color));
    switch (t.kind) {
      case ClosureTerm::Kind::lambert:
        lobe.type = LobeType::lambert;
        lobe.lambert = {c};
        break;
      case ClosureTerm::Kind::phong: {
        Color ks = clamp01(get(t.specular));
        Color sum = c + ks;
        for (int i = 0; i < 3; ++i)
          if (sum[i] > 1.f) {
            c[i] /= sum[i];
            ks[i] /= sum[i];
          }
        lobe.type = LobeType::phong;
        lobe.phong = {c, ks, std::clamp(get(t.scalar).r, 0.f, 1e6f)};
        break;
      }
      case ClosureTerm::Kind::mirror:
        lobe.type = LobeType::mirror;
        lobe.mirror = {c};
        break;
      case ClosureTerm::Kind::dielectric:
        lobe.type = LobeType::dielectric;
        lobe.dielectric = {std::clamp(get(t.eta).r, 1e-3f, 100.f), c};
        break;
      case ClosureTerm::Kind::conductor:
        lobe.type = LobeType::conductor;
        lobe.conductor = {non_negative(get(t.eta)), non_negative(get(t.k))};
        w *= non_negative(get(t.specular));
        break;
      case ClosureTerm::Kind::rough_conductor:
      case ClosureTerm::Kind::rough_dielectric: {
        float a = std::clamp(get(t.scalar).r, 0.f, 1.f);
        if (t.alpha_from_roughness) a = roughness_to_alpha(a);
        a = std::max(a, 1e-3f);
        if (t.kind == ClosureTerm::Kind::rough_conductor) {
          lobe.type = LobeType::rough_conductor;
          lobe.rough_conductor = {non_negative(get(t.eta)), non_negative(get(t.k)), a};
          w *= non_negative(get(t.specular));
        } else {
          lobe.type = LobeType::rough_dielectric;
          lobe.rough_dielectric = {std::clamp(get(t.eta).r, 1e-3f, 100.f), a, c};
        }
        break;
      }
      case ClosureTerm::Kind::lafortune:
        lobe.type = LobeType::lafortune;
        lobe.lafortune = {&lafortune_terms[t.lafortune], c, non_negative(get(t.specular))};
        break;
      case ClosureTerm::Kind::emission:
        continue;  // not a lobe (skipped above)
    }
    sink(lobe, w);
  }
}

void CompiledMaterial::finalize() {
  needs_differentials_ = program.needs_differentials() || normal.kind != NormalPerturbation::Kind::none;
  needs_object_space_ = program.needs_object_space();
  // Constant folding: without textures every lobe is known at load, so build_bsdf only copies them.
  constant_ = program.empty();
  // (Lafortune lobes point into lafortune_terms, which a copy of the material would not share.)
  for (const ClosureTerm& t : terms)
    constant_ = constant_ && t.factors.empty() && t.kind != ClosureTerm::Kind::lafortune;
  constant_lobes_.clear();
  if (constant_) {
    Registers none{};
    lobes(none, [&](const Lobe& lobe, const Color& w) { constant_lobes_.emplace_back(lobe, w); });
  }
}

ViewResponse CompiledMaterial::view_response(const ShadingPoint& sp) const {
  BSDF b(Frame(sp.N), sp.N);
  build_bsdf(sp, b);
  return b.view_response();
}

Color CompiledMaterial::emission(const Registers& regs, bool front) const {
  Color L(0.f);
  for (const ClosureTerm& t : terms)
    if (t.kind == ClosureTerm::Kind::emission && (front || t.two_sided))
      L += term_weight(t, regs) * non_negative(TextureProgram::get(t.color, regs)) *
           std::max(0.f, TextureProgram::get(t.scalar, regs).r);
  return L;
}

Color CompiledMaterial::emission(const ShadingPoint& sp, bool front) const {
  Registers regs;
  eval_textures(sp, regs);
  return emission(regs, front);
}

Color CompiledMaterial::average_emission() const {
  if (!has_textured_emission()) return emission(ShadingPoint{}, true);
  // Average over a stratified grid of uv (procedural and image textures alike): an estimate of the
  // mean for light selection only, so its accuracy affects noise, never the expected value.
  Color L(0.f);
  constexpr int kGrid = 16;
  ShadingPoint sp;
  Registers regs;
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      sp.uv = Vec2((float(i) + 0.5f) / kGrid, (float(j) + 0.5f) / kGrid);
      sp.duv_dx = Vec2(1.f / kGrid, 0.f);
      sp.duv_dy = Vec2(0.f, 1.f / kGrid);
      eval_textures(sp, regs);
      L += emission(regs, true);
    }
  return L / float(kGrid * kGrid);
}

}  // namespace nytr::pbs

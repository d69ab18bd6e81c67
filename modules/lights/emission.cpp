// lights/emission.cpp — sampling rays leaving the lights (LightSet::sample_Le / pdf_Le): the
// light-side counterpart of sample_Li, for light tracing, bidirectional path tracing and photon
// shooting. The contract (units of Le, the densities, the flux a ray carries) is in lights.h.
//
// Distant lights (directional with or without size, environments) emit from a disk of the scene's
// bounding-sphere radius r perpendicular to the direction, centred one radius before the sphere's
// centre: every ray that can reach the scene starts on it, and the flux through it, π r² times the
// radiance integrated over the directions, is the power finalize() estimated for choosing lights.
#include <algorithm>

#include "lights/lights.h"
#include "sampling/warps.h"

namespace nytr::lights {

namespace {

// Emitted radiance of a triangle light at barycentrics b on the front or back face.
Color triangle_emission(const Light& l, const Vec3& b, const Vec3& p, bool front, Vec2* uv) {
  *uv = l.uv0 * b.x + l.uv1 * b.y + l.uv2 * b.z;
  if (l.constant_emission) return front ? l.emission_front : l.emission_back;
  pbs::ShadingPoint sp;
  sp.P = p;
  sp.N = l.normal;
  sp.uv = *uv;
  sp.object_id = l.object_id;
  return l.material->emission(sp, front);
}

float disk_pdf(float radius) { return 1.f / (kPi * radius * radius); }

// Directions sample_Le draws on a cone's edge come back from the normalisation a few ulps outside
// it; pdf_Le accepts them (the support is widened by this much in cos θ, ~10 float ulps at 1).
constexpr float kConeSlack = 1e-6f;

}  // namespace

std::optional<EmissionSample> LightSet::sample_Le(const Light& l, Vec2 u_pos, Vec2 u_dir) const {
  EmissionSample s;
  // The distant lights' disk for a direction already in s.dir.
  auto distant_origin = [&]() {
    Frame f(s.dir);
    Vec2 d = sampling::square_to_concentric_disk(u_pos) * radius_;
    s.p = center_ - s.dir * radius_ + f.s * d.x + f.t * d.y;
    s.n = s.dir;
    s.pdf_pos = disk_pdf(radius_);
  };
  switch (l.type) {
    case LightType::point:
    case LightType::spot: {
      s.p = l.position;
      s.pdf_pos = 1.f;
      s.delta_pos = true;
      s.Le = l.intensity;
      if (l.type == LightType::point) {
        s.dir = sampling::square_to_uniform_sphere(u_dir);
        s.pdf_dir = sampling::uniform_sphere_pdf();
        return s;
      }
      if (!(l.cos_outer < 1.f)) return std::nullopt;
      Vec3 local = sampling::square_to_uniform_cone(u_dir, l.cos_outer);
      s.dir = glm::normalize(Frame(l.axis).to_world(local));
      s.pdf_dir = sampling::uniform_cone_pdf(l.cos_outer);
      // The fall-off of sample_Li (smoothstep between the cones) on the cosine with the axis.
      float c = local.z;
      if (c < l.cos_inner) {
        float t = std::clamp((c - l.cos_outer) / (l.cos_inner - l.cos_outer), 0.f, 1.f);
        s.Le *= t * t * (3.f - 2.f * t);
      }
      return s;
    }
    case LightType::directional: {
      if (l.cos_max >= 1.f) {
        s.dir = -l.axis;
        s.Le = l.irradiance;
        s.pdf_dir = 1.f;
        s.delta_dir = true;
      } else {
        s.dir = -glm::normalize(Frame(l.axis).to_world(sampling::square_to_uniform_cone(u_dir, l.cos_max)));
        s.Le = l.disk_radiance();
        s.pdf_dir = sampling::uniform_cone_pdf(l.cos_max);
      }
      distant_origin();
      return s;
    }
    case LightType::constant_environment: {
      s.dir = -sampling::square_to_uniform_sphere(u_dir);
      s.Le = l.radiance;
      s.pdf_dir = sampling::uniform_sphere_pdf();
      distant_origin();
      return s;
    }
    case LightType::image_environment: {
      float pdf = 0.f;
      Vec3 wi = l.env->sample(u_dir, &pdf);
      if (!(pdf > 0.f)) return std::nullopt;
      s.dir = -wi;
      s.Le = l.env->eval(wi);
      s.pdf_dir = pdf;
      distant_origin();
      return s;
    }
    case LightType::triangle: {
      if (!(l.area > 0.f)) return std::nullopt;
      Vec3 b = sampling::square_to_uniform_triangle(u_pos);
      s.p = l.v0 * b.x + l.v1 * b.y + l.v2 * b.z;
      s.pdf_pos = 1.f / l.area;
      bool front = true;
      float side_pmf = 1.f;
      if (l.two_sided) {
        side_pmf = 0.5f;
        front = u_dir.x < 0.5f;
        u_dir.x = front ? 2.f * u_dir.x : 2.f * u_dir.x - 1.f;
        u_dir.x = std::min(u_dir.x, 0x1.fffffep-1f);
      }
      s.n = front ? l.normal : -l.normal;
      Vec3 local = sampling::square_to_cosine_hemisphere(u_dir);
      if (!(local.z > 1e-7f)) return std::nullopt;
      s.dir = glm::normalize(Frame(s.n).to_world(local));
      s.pdf_dir = side_pmf * sampling::cosine_hemisphere_pdf(local.z);
      s.Le = triangle_emission(l, b, s.p, front, &s.uv);
      return s;
    }
  }
  return std::nullopt;
}

void LightSet::pdf_Le(const Light& l, const Vec3& p, const Vec3& n, const Vec3& dir, float* pdf_pos,
                      float* pdf_dir) const {
  (void)n;
  *pdf_pos = 0.f;
  *pdf_dir = 0.f;
  // A point of the distant lights' disk for direction dir.
  auto on_disk = [&]() {
    Vec3 d = p - (center_ - dir * radius_);
    float along = glm::dot(d, dir);
    Vec3 across = d - dir * along;
    // The disk is a plane: points off it (beyond rounding) were not produced by sample_Le.
    if (std::abs(along) > 1e-3f * radius_ || glm::dot(across, across) > radius_ * radius_ * (1.f + 1e-5f)) return 0.f;
    return disk_pdf(radius_);
  };
  switch (l.type) {
    case LightType::point:
      *pdf_pos = 1.f;
      *pdf_dir = sampling::uniform_sphere_pdf();
      return;
    case LightType::spot:
      *pdf_pos = 1.f;
      if (l.cos_outer < 1.f && glm::dot(dir, l.axis) >= l.cos_outer - kConeSlack)
        *pdf_dir = sampling::uniform_cone_pdf(l.cos_outer);
      return;
    case LightType::directional:
      *pdf_pos = on_disk();
      if (l.cos_max >= 1.f)
        *pdf_dir = 1.f;
      else if (glm::dot(-dir, l.axis) >= l.cos_max - kConeSlack)
        *pdf_dir = sampling::uniform_cone_pdf(l.cos_max);
      return;
    case LightType::constant_environment:
      *pdf_pos = on_disk();
      *pdf_dir = sampling::uniform_sphere_pdf();
      return;
    case LightType::image_environment:
      *pdf_pos = on_disk();
      *pdf_dir = l.env->pdf(-dir);
      return;
    case LightType::triangle: {
      if (!(l.area > 0.f)) return;
      *pdf_pos = 1.f / l.area;
      float c = glm::dot(dir, l.normal);
      if (!l.two_sided && c <= 0.f) return;
      *pdf_dir = (l.two_sided ? 0.5f : 1.f) * std::abs(c) * kInvPi;
      return;
    }
  }
}

}  // namespace nytr::lights

#include "lights/lights.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/log.h"
#include "sampling/distribution.h"
#include "sampling/spherical.h"
#include "sampling/warps.h"

namespace nytr::lights {

// ---- environment map ----

EnvironmentMap::EnvironmentMap(std::shared_ptr<const imageio::Image> image, Color scale, const Mat4& rotation,
                               const std::string& source)
    : width_(image->width), height_(image->height) {
  to_world_ = glm::mat3(rotation);
  to_map_ = glm::transpose(to_world_);
  const int w = width_, h = height_;
  const size_t n = size_t(w) * size_t(h);
  rgb_.resize(n * 3);
  double sum[3] = {0, 0, 0};
  for (size_t t = 0; t < n; ++t) {
    bool bad = false;
    for (size_t c = 0; c < 3; ++c) {
      float v = image->rgb[3 * t + c];
      if (!(v >= 0.f) || !std::isfinite(v)) {
        bad = true;
        v = 0.f;
      }
      rgb_[3 * t + c] = v * scale[int(c)];
      sum[c] += rgb_[3 * t + c];
    }
    clamped_ += bad;
  }
  average_ = Color(float(sum[0] / double(n)), float(sum[1] / double(n)), float(sum[2] / double(n)));
  const std::string name = source.empty() ? std::string("environment map") : source;
  if (clamped_ > 0) {
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.3g", 100.0 * double(clamped_) / double(n));
    log::warn(name + ": " + std::to_string(clamped_) + " of " + std::to_string(n) + " texels (" + pct +
              " %) are negative or not finite; set to 0");
  }
  // Luminance per texel, then the integral of its bilinear interpolation over each texel: the
  // 1D weights 1/8, 3/4, 1/8 of the texel and its neighbours in each direction (wrapping in x,
  // clamped in y, as eval() interpolates).
  std::vector<float> lum(n), row(n), weights(n);
  for (size_t i = 0; i < n; ++i)
    lum[i] = std::max(0.f, luminance(Color(rgb_[3 * i], rgb_[3 * i + 1], rgb_[3 * i + 2])));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t r = size_t(y) * size_t(w);
      row[r + size_t(x)] =
          0.75f * lum[r + size_t(x)] + 0.125f * (lum[r + size_t((x + w - 1) % w)] + lum[r + size_t((x + 1) % w)]);
    }
  double total = 0, largest = 0;
  for (int y = 0; y < h; ++y) {
    const float sin_theta = std::sin((float(y) + 0.5f) / float(h) * kPi);
    const size_t up = size_t(std::max(y - 1, 0)) * size_t(w), here = size_t(y) * size_t(w),
                 down = size_t(std::min(y + 1, h - 1)) * size_t(w);
    for (int x = 0; x < w; ++x) {
      const size_t xi = size_t(x);
      weights[here + xi] = (0.75f * row[here + xi] + 0.125f * (row[up + xi] + row[down + xi])) * sin_theta;
      const double p = double(lum[here + xi]) * double(sin_theta);
      total += p;
      largest = std::max(largest, p);
    }
  }
  max_share_ = total > 0 ? float(largest / total) : 0.f;
  if (max_share_ > 0.5f) {
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.0f", 100.0 * double(max_share_));
    log::warn(name + ": one texel holds " + pct +
              " % of the map's power (a sun a texel wide?): light sampling finds it, but surfaces that see it "
              "through glossy or specular paths will show fireflies; a larger or blurred sun, or a directional "
              "light for it, renders cleaner");
  }
  dist_ = std::make_unique<sampling::Distribution2D>(weights, w, h);
}

EnvironmentMap::~EnvironmentMap() = default;

Vec2 EnvironmentMap::to_uv(const Vec3& world_dir) const { return sampling::direction_to_latlong(to_map_ * world_dir); }

Color EnvironmentMap::texel(int x, int y) const {
  const float* p = &rgb_[(size_t(y) * size_t(width_) + size_t(x)) * 3];
  return Color(p[0], p[1], p[2]);
}

Color EnvironmentMap::eval(const Vec3& world_dir) const {
  // Bilinear between texel centres: wrap in longitude, clamp at the poles.
  const Vec2 uv = to_uv(world_dir);
  const float fx = uv.x * float(width_) - 0.5f, fy = uv.y * float(height_) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float tx = fx - x0f, ty = fy - y0f;
  auto wrap = [&](int x) { return ((x % width_) + width_) % width_; };
  const int x0 = wrap(int(x0f)), x1 = wrap(int(x0f) + 1);
  const int y0 = std::clamp(int(y0f), 0, height_ - 1), y1 = std::clamp(int(y0f) + 1, 0, height_ - 1);
  return (texel(x0, y0) * (1.f - tx) + texel(x1, y0) * tx) * (1.f - ty) +
         (texel(x0, y1) * (1.f - tx) + texel(x1, y1) * tx) * ty;
}

Vec3 EnvironmentMap::sample(Vec2 u, float* pdf) const {
  float pdf_uv = 0.f;
  Vec2 uv = dist_->sample(u, &pdf_uv);
  (void)pdf_uv;
  Vec3 dir = to_world_ * sampling::latlong_to_direction(uv);
  // The density of the direction as pdf() computes it, so MIS weights agree exactly.
  *pdf = this->pdf(dir);
  return dir;
}

float EnvironmentMap::pdf(const Vec3& world_dir) const {
  Vec2 uv = to_uv(world_dir);
  float sin_theta = std::sin(uv.y * kPi);
  return sin_theta > 0.f ? dist_->pdf(uv) / (2.f * kPi * kPi * sin_theta) : 0.f;
}

// ---- light set ----

LightSet::LightSet() = default;
LightSet::~LightSet() = default;
LightSet::LightSet(LightSet&&) noexcept = default;
LightSet& LightSet::operator=(LightSet&&) noexcept = default;

void LightSet::add(Light light) {
  if (light.is_environment()) {
    if (env_index_ >= 0) throw RuntimeError("a scene has at most one environment light");
    env_index_ = int(lights_.size());
  }
  if (light.type == LightType::triangle) {
    Vec3 c = glm::cross(light.v1 - light.v0, light.v2 - light.v0);
    light.area = 0.5f * glm::length(c);
    light.normal = light.area > 0.f ? glm::normalize(c) : Vec3(0, 0, 1);
    light.constant_emission = !light.material->has_textured_emission();
    if (light.constant_emission) {
      pbs::ShadingPoint sp;
      light.emission_front = light.material->emission(sp, true);
      light.emission_back = light.material->emission(sp, false);
    }
  }
  lights_.push_back(std::move(light));
}

float LightSet::power(const Light& l) const {
  switch (l.type) {
    case LightType::point:
      return 4.f * kPi * luminance(l.intensity);
    case LightType::spot:
      return 2.f * kPi * (1.f - 0.5f * (l.cos_inner + l.cos_outer)) * luminance(l.intensity);
    case LightType::directional:
      return kPi * radius_ * radius_ * luminance(l.irradiance);
    case LightType::constant_environment:
      return 4.f * kPi * kPi * radius_ * radius_ * luminance(l.radiance);
    case LightType::image_environment:
      return 4.f * kPi * kPi * radius_ * radius_ * luminance(l.env->average());
    default:
      return (l.two_sided ? 2.f : 1.f) * kPi * l.area * luminance(l.material->average_emission());
  }
}

void LightSet::finalize(const Bounds3& b) {
  if (!b.empty()) {
    center_ = b.center();
    radius_ = std::max(1e-3f, 0.5f * glm::length(b.extent()));
  }
  std::vector<float> w;
  for (const Light& l : lights_) w.push_back(std::max(0.f, power(l)));
  if (w.empty()) w.push_back(0.f);
  escaped_.clear();
  for (size_t i = 0; i < lights_.size(); ++i)
    if (lights_[i].is_environment() || (lights_[i].type == LightType::directional && lights_[i].cos_max < 1.f))
      escaped_.push_back(int(i));
  choice_ = std::make_unique<sampling::Distribution1D>(w);
}

int LightSet::choose(float u, float* pmf, float* u_remapped) const {
  if (lights_.empty()) return -1;
  return choice_->sample_discrete(u, pmf, u_remapped);
}

float LightSet::choice_pmf(int index) const { return lights_.empty() ? 0.f : choice_->pmf(size_t(index)); }

std::optional<LightSample> LightSet::sample_Li(const Light& l, const Vec3& p, Vec2 u) const {
  LightSample s;
  switch (l.type) {
    case LightType::point:
    case LightType::spot: {
      Vec3 d = l.position - p;
      float d2 = glm::dot(d, d);
      if (!(d2 > 0.f)) return std::nullopt;
      s.dist = std::sqrt(d2);
      s.wi = d / s.dist;
      s.L = l.intensity / d2;
      if (l.type == LightType::spot) {
        // Smooth fall-off between the inner and outer cone (smoothstep, as pbrt-v4).
        float c = glm::dot(-s.wi, l.axis);
        if (c <= l.cos_outer) return std::nullopt;
        if (c < l.cos_inner) {
          float t = (c - l.cos_outer) / (l.cos_inner - l.cos_outer);
          s.L *= t * t * (3.f - 2.f * t);
        }
      }
      s.pdf = 1.f;
      s.delta = true;
      return s;
    }
    case LightType::directional: {
      s.dist = kInfinity;
      if (l.cos_max >= 1.f) {
        s.wi = l.axis;
        s.L = l.irradiance;
        s.pdf = 1.f;
        s.delta = true;
        return s;
      }
      Frame f(l.axis);
      s.wi = f.to_world(sampling::square_to_uniform_cone(u, l.cos_max));
      s.pdf = sampling::uniform_cone_pdf(l.cos_max);
      // Uniform disk of radiance L gives irradiance E = L π sin²θmax at normal incidence.
      s.L = l.disk_radiance();
      return s;
    }
    case LightType::constant_environment: {
      s.wi = sampling::square_to_uniform_sphere(u);
      s.pdf = sampling::uniform_sphere_pdf();
      s.L = l.radiance;
      s.dist = kInfinity;
      return s;
    }
    case LightType::image_environment: {
      s.wi = l.env->sample(u, &s.pdf);
      if (!(s.pdf > 0.f)) return std::nullopt;
      s.L = l.env->eval(s.wi);
      s.dist = kInfinity;
      return s;
    }
    case LightType::triangle: {
      Vec3 b = sampling::square_to_uniform_triangle(u);
      Vec3 q = l.v0 * b.x + l.v1 * b.y + l.v2 * b.z;
      Vec3 d = q - p;
      float d2 = glm::dot(d, d);
      if (!(d2 > 0.f)) return std::nullopt;
      s.dist = std::sqrt(d2);
      s.wi = d * (1.f / s.dist);  // one division, not three
      float cos_l = -glm::dot(s.wi, l.normal);
      bool front = cos_l > 0.f;
      if (!front && !l.two_sided) return std::nullopt;
      cos_l = std::abs(cos_l);
      if (!(cos_l > 1e-7f)) return std::nullopt;
      if (l.constant_emission) {
        s.L = front ? l.emission_front : l.emission_back;
      } else {
        pbs::ShadingPoint sp;
        sp.P = q;
        sp.N = l.normal;
        sp.uv = l.uv0 * b.x + l.uv1 * b.y + l.uv2 * b.z;
        sp.object_id = l.object_id;
        s.L = l.material->emission(sp, front);
      }
      s.pdf = d2 / (cos_l * l.area);
      return s;
    }
  }
  return std::nullopt;
}

float LightSet::pdf_Li(const Light& l, const Vec3& p, const Vec3& wi, float dist) const {
  switch (l.type) {
    case LightType::directional:
      if (l.cos_max >= 1.f) return 0.f;
      return glm::dot(wi, l.axis) >= l.cos_max ? sampling::uniform_cone_pdf(l.cos_max) : 0.f;
    case LightType::constant_environment:
      return sampling::uniform_sphere_pdf();
    case LightType::image_environment:
      return l.env->pdf(wi);
    case LightType::triangle: {
      float cos_l = std::abs(glm::dot(wi, l.normal));
      if (!(cos_l > 1e-7f)) return 0.f;
      return dist * dist / (cos_l * l.area);
    }
    default:
      return 0.f;
  }
}

Color LightSet::environment_Le(const Vec3& dir) const {
  if (env_index_ < 0) return Color(0.f);
  const Light& l = lights_[size_t(env_index_)];
  return l.type == LightType::constant_environment ? l.radiance : l.env->eval(dir);
}

Color LightSet::escaped_Le(const Light& l, const Vec3& dir) const {
  switch (l.type) {
    case LightType::constant_environment:
      return l.radiance;
    case LightType::image_environment:
      return l.env->eval(dir);
    case LightType::directional:
      if (l.cos_max < 1.f && glm::dot(dir, l.axis) >= l.cos_max) return l.disk_radiance();
      return Color(0.f);
    default:
      return Color(0.f);
  }
}

}  // namespace nytr::lights

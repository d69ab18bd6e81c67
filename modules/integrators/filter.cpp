#include "integrators/filter.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sampling/distribution.h"

namespace nytr::integrators {

namespace {

// Mitchell-Netravali cubic on [0, 2] (B = C = 1/3).
float mitchell1(float x) {
  constexpr float B = 1.f / 3.f, C = 1.f / 3.f;
  x = std::abs(x);
  if (x < 1.f)
    return ((12.f - 9.f * B - 6.f * C) * x * x * x + (-18.f + 12.f * B + 6.f * C) * x * x + (6.f - 2.f * B)) / 6.f;
  if (x < 2.f)
    return ((-B - 6.f * C) * x * x * x + (6.f * B + 30.f * C) * x * x + (-12.f * B - 48.f * C) * x +
            (8.f * B + 24.f * C)) /
           6.f;
  return 0.f;
}

}  // namespace

PixelFilter::PixelFilter(const scene::FilterDesc& d) : type_(d.type), radius_(d.radius) {
  static const char* kTypes[] = {"box", "triangle", "gaussian", "mitchell", "blackman_harris"};
  if (std::find_if(std::begin(kTypes), std::end(kTypes), [&](const char* t) { return type_ == t; }) == std::end(kTypes))
    throw UsageError("unknown filter '" + type_ + "'");
  if (!(radius_ > 0.f)) throw UsageError("filter radius must be positive");
  unit_box_ = type_ == "box" && radius_ == 0.5f;
  if (type_ == "box") {
    integral_ = 4.f * radius_ * radius_;
    return;
  }
  // Tabulated at cell centres, 32 cells per pixel of radius (at most 512 per axis).
  grid_ = std::clamp(int(std::ceil(64.f * radius_)), 16, 512);
  table_.resize(size_t(grid_) * size_t(grid_));
  std::vector<float> f1(static_cast<size_t>(grid_)), weights(table_.size());
  for (int i = 0; i < grid_; ++i) f1[size_t(i)] = eval1(((float(i) + 0.5f) / float(grid_) * 2.f - 1.f) * radius_);
  double sum = 0, abs_sum = 0;
  for (int y = 0; y < grid_; ++y)
    for (int x = 0; x < grid_; ++x) {
      float v = f1[size_t(x)] * f1[size_t(y)];
      table_[size_t(y) * size_t(grid_) + size_t(x)] = v;
      weights[size_t(y) * size_t(grid_) + size_t(x)] = std::abs(v);
      sum += v;
      abs_sum += std::abs(v);
    }
  const double cell = double(2.f * radius_ / float(grid_));
  integral_ = float(sum * cell * cell);
  if (!(sum > 0))
    throw UsageError("filter '" + type_ + "' has no positive integral at radius " + std::to_string(radius_));
  abs_over_signed_ = float(abs_sum / sum);
  dist_ = std::make_unique<sampling::Distribution2D>(weights, grid_, grid_);
}

PixelFilter::~PixelFilter() = default;
PixelFilter::PixelFilter(PixelFilter&&) noexcept = default;
PixelFilter& PixelFilter::operator=(PixelFilter&&) noexcept = default;

float PixelFilter::eval1(float x) const {
  const float r = radius_;
  if (std::abs(x) > r) return 0.f;
  if (type_ == "box") return 1.f;
  if (type_ == "triangle") return std::max(0.f, 1.f - std::abs(x) / r);
  if (type_ == "gaussian") {
    const float sigma = r / 3.f, k = -0.5f / (sigma * sigma);
    return std::max(0.f, std::exp(k * x * x) - std::exp(k * r * r));
  }
  if (type_ == "mitchell") return mitchell1(2.f * x / r);
  // Blackman-Harris (four terms) over [-r, r].
  const float t = 0.5f + 0.5f * x / r;
  return 0.35875f - 0.48829f * std::cos(2.f * kPi * t) + 0.14128f * std::cos(4.f * kPi * t) -
         0.01168f * std::cos(6.f * kPi * t);
}

float PixelFilter::eval(Vec2 d) const { return eval1(d.x) * eval1(d.y); }

Vec2 PixelFilter::sample(Vec2 u, float* weight) const {
  if (!dist_) {
    *weight = 1.f;
    return (2.f * u - 1.f) * radius_;
  }
  Vec2 p = dist_->sample(u);
  int cx = std::clamp(int(p.x * float(grid_)), 0, grid_ - 1), cy = std::clamp(int(p.y * float(grid_)), 0, grid_ - 1);
  float v = table_[size_t(cy) * size_t(grid_) + size_t(cx)];
  *weight = v < 0.f ? -abs_over_signed_ : abs_over_signed_;
  return (2.f * p - 1.f) * radius_;
}

Vec2 PixelFilter::sample_film(int x, int y, Vec2 u, float* weight) const {
  if (unit_box_) {
    *weight = 1.f;
    return Vec2(float(x), float(y)) + u;
  }
  return Vec2(float(x) + 0.5f, float(y) + 0.5f) + sample(u, weight);
}

void PixelFilter::splat_weights(Vec2 p, int width, int height, std::vector<PixelWeight>& out) const {
  if (unit_box_) {
    int x = int(std::floor(p.x)), y = int(std::floor(p.y));
    if (x >= 0 && x < width && y >= 0 && y < height) out.push_back({x, y, 1.f});
    return;
  }
  const float inv = 1.f / integral_;
  const int x0 = std::max(0, int(std::ceil(p.x - 0.5f - radius_))),
            x1 = std::min(width - 1, int(std::floor(p.x - 0.5f + radius_)));
  const int y0 = std::max(0, int(std::ceil(p.y - 0.5f - radius_))),
            y1 = std::min(height - 1, int(std::floor(p.y - 0.5f + radius_)));
  for (int y = y0; y <= y1; ++y) {
    float fy = eval1(p.y - (float(y) + 0.5f));
    if (fy == 0.f) continue;
    for (int x = x0; x <= x1; ++x) {
      float f = eval1(p.x - (float(x) + 0.5f)) * fy;
      if (f != 0.f) out.push_back({x, y, f * inv});
    }
  }
}

}  // namespace nytr::integrators

// integrators/filter.h — pixel reconstruction filters, applied by filter importance sampling
// (Ernst et al. 2006, "Filter Importance Sampling"; pbrt-v4 §8.8): a camera sample's position is
// drawn from the filter around its pixel's centre and the sample lands in its own pixel with the
// weight f / pdf (1 for the non-negative filters; ±∫|f| / ∫f for mitchell's negative lobes). The
// film stays a per-pixel mean (film.h): no sample is shared between pixels, so tiles never touch.
//
// Filters and their radius r (pixels; f is 0 beyond it, on both axes, separable):
//   box             f = 1                               default r = 0.5 (one pixel: today's images)
//   triangle        f = max(0, 1 - |x| / r)             default r = 1
//   gaussian        f = max(0, g(x) - g(r)), g(x) = exp(-x² / (2σ²)), σ = r / 3; default r = 1.5
//   mitchell        Mitchell & Netravali 1988, B = C = 1/3, over [-r, r]; default r = 2
//   blackman_harris the four-term Blackman-Harris window over [-r, r]; default r = 2
// Splats (light tracing, bidirectional t = 1) go to every pixel whose filter covers the point,
// weighted by f / ∫f (splat_weights).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/math.h"
#include "scene/scene.h"

namespace nytr::sampling {
class Distribution2D;
}

namespace nytr::integrators {

class PixelFilter {
 public:
  explicit PixelFilter(const scene::FilterDesc& desc);
  ~PixelFilter();
  PixelFilter(PixelFilter&&) noexcept;
  PixelFilter& operator=(PixelFilter&&) noexcept;

  const std::string& type() const { return type_; }
  float radius() const { return radius_; }
  // The one-pixel box: the camera position is the pixel corner plus u, bit for bit as before
  // filters existed.
  bool is_unit_box() const { return unit_box_; }
  // f(x, y), offsets from the pixel centre in pixels.
  float eval(Vec2 d) const;
  // The film position of a camera sample of pixel (x, y) from the pixel dimension u, and its weight.
  Vec2 sample_film(int x, int y, Vec2 u, float* weight) const;
  // Offset from the pixel centre with density ∝ |f| (tabulated: piecewise constant on a fine grid,
  // the weight carrying f's sign and the normalisation).
  Vec2 sample(Vec2 u, float* weight) const;
  // The pixels a splat at film position p reaches, with weights f(p - centre) / ∫f (summing to 1
  // over the plane). Appends to `out` as (x, y, weight), pixels inside [0, w) x [0, h).
  struct PixelWeight {
    int x, y;
    float weight;
  };
  void splat_weights(Vec2 p, int width, int height, std::vector<PixelWeight>& out) const;
  // ∫f over the plane (the tabulated one).
  float integral() const { return integral_; }

 private:
  float eval1(float x) const;
  std::string type_;
  float radius_ = 0.5f;
  bool unit_box_ = true;
  int grid_ = 0;  // tabulation cells per axis
  std::vector<float> table_;
  std::unique_ptr<sampling::Distribution2D> dist_;
  float integral_ = 1.f, abs_over_signed_ = 1.f;
};

}  // namespace nytr::integrators

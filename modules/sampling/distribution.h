// sampling/distribution.h — piecewise-constant distributions built from tabulated weights
// (environment maps, light selection, emissive-triangle areas), with their inverses.
//
// Construction allocates (once, at scene load); sampling and evaluation do not, and are inline.
// Weights that are negative or not finite count as 0. When every weight is 0 the distribution is
// uniform (so sampling still returns something valid) and integral() reports 0: a caller that must
// not sample a black light checks integral() first.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "core/math.h"

namespace nytr::sampling {

// A density on [0, 1) proportional to the step function with value weights[i] on
// [i/n, (i+1)/n); equivalently a discrete distribution over the n indices.
class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(std::span<const float> weights);

  size_t size() const { return func_.size(); }
  // Integral of the step function over [0, 1] (the mean weight); 0 if all weights are 0.
  float integral() const { return integral_; }

  // Probability of index i (weights[i] / sum of weights).
  float pmf(size_t i) const { return integral_ > 0.f ? func_[i] / (integral_ * float(size())) : 1.f / float(size()); }
  // Density at x in [0, 1) with respect to length.
  float pdf(float x) const { return integral_ > 0.f ? func_[bin(x)] / integral_ : 1.f; }

  // Continuous sample x in [0, 1) by inversion of the piecewise-linear CDF; *pdf = pdf(x),
  // *index the bin of x. Never lands in a zero-weight bin.
  float sample_continuous(float u, float* pdf = nullptr, int* index = nullptr) const {
    int i = find(u);
    float c0 = cdf_[i], c1 = cdf_[i + 1];
    float du = c1 > c0 ? (u - c0) / (c1 - c0) : 0.f;
    if (pdf) *pdf = this->pdf_bin(i);
    if (index) *index = i;
    float x = (float(i) + std::clamp(du, 0.f, 1.f)) / float(size());
    // Rounding may push x across a bin edge; keep it in bin i so that pdf(x) agrees.
    if (bin(x) != i) [[unlikely]]
      x = nudge_into_bin(x, i);
    return std::min(x, kOneMinusEpsilon);
  }
  // Discrete sample: the index, its probability, and u re-stretched to [0, 1) within the chosen
  // bin so that it can drive a further, independent choice.
  int sample_discrete(float u, float* pmf = nullptr, float* u_remapped = nullptr) const {
    int i = find(u);
    if (pmf) *pmf = this->pmf(size_t(i));
    if (u_remapped) {
      float c0 = cdf_[i], c1 = cdf_[i + 1];
      *u_remapped = std::clamp(c1 > c0 ? (u - c0) / (c1 - c0) : 0.f, 0.f, kOneMinusEpsilon);
    }
    return i;
  }
  // The CDF at x: the u that sample_continuous maps to x (inverse of the continuous sampling).
  float invert(float x) const {
    int i = bin(x);
    float t = std::clamp(x * float(size()) - float(i), 0.f, 1.f);
    return cdf_[i] + t * (cdf_[i + 1] - cdf_[i]);
  }

  const std::vector<float>& weights() const { return func_; }
  const std::vector<float>& cdf() const { return cdf_; }

 private:
  int bin(float x) const { return std::clamp(int(x * float(size())), 0, int(size()) - 1); }
  float nudge_into_bin(float x, int i) const {
    while (bin(x) > i) x = std::nextafter(x, 0.f);
    while (bin(x) < i) x = std::nextafter(x, 1.f);
    return x;
  }
  float pdf_bin(int i) const { return integral_ > 0.f ? func_[i] / integral_ : 1.f; }
  // The last bin i with cdf[i] <= u: skips zero-width bins.
  int find(float u) const {
    auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end() - 1, u);
    return std::clamp(int(it - cdf_.begin()) - 1, 0, int(size()) - 1);
  }

  std::vector<float> func_;
  std::vector<float> cdf_;  // size() + 1 entries, cdf_[0] = 0, cdf_.back() = 1
  float integral_ = 0.f;
};

// A density on [0, 1)^2 proportional to a grid of nu x nv weights (row-major, row v holds
// weights[v * nu + u]), sampled as a marginal over rows then a conditional within the row
// (pbrt's PiecewiseConstant2D). For a lat-long map, x is u (column) and y is v (row); see
// spherical.h for the sin(theta) weighting and the change to solid angle.
class Distribution2D {
 public:
  Distribution2D() = default;
  Distribution2D(std::span<const float> weights, int nu, int nv);

  int nu() const { return int(conditional_.empty() ? 0 : conditional_[0].size()); }
  int nv() const { return int(conditional_.size()); }
  // Integral of the step function over the unit square (mean weight).
  float integral() const { return marginal_.integral(); }

  // Point of [0, 1)^2 with density *pdf (per unit area).
  Vec2 sample(Vec2 u, float* pdf = nullptr) const {
    float pdf_v, pdf_u;
    int v;
    float y = marginal_.sample_continuous(u.y, &pdf_v, &v);
    float x = conditional_[v].sample_continuous(u.x, &pdf_u);
    if (pdf) *pdf = pdf_u * pdf_v;
    return Vec2(x, y);
  }
  float pdf(Vec2 p) const {
    int v = std::clamp(int(p.y * float(nv())), 0, nv() - 1);
    return marginal_.pdf(p.y) * conditional_[v].pdf(p.x);
  }
  // The u that sample() maps to p.
  Vec2 invert(Vec2 p) const {
    int v = std::clamp(int(p.y * float(nv())), 0, nv() - 1);
    return Vec2(conditional_[v].invert(p.x), marginal_.invert(p.y));
  }

  const Distribution1D& marginal() const { return marginal_; }
  const Distribution1D& conditional(int v) const { return conditional_[v]; }

 private:
  std::vector<Distribution1D> conditional_;
  Distribution1D marginal_;
};

}  // namespace nytr::sampling

// sampling/distribution.cpp — construction of the tabulated distributions.
#include "sampling/distribution.h"

#include "core/check.h"

namespace nytr::sampling {

Distribution1D::Distribution1D(std::span<const float> weights) : func_(weights.begin(), weights.end()) {
  NYTR_CHECK(!weights.empty());
  size_t n = func_.size();
  for (float& f : func_)
    if (!(f > 0.f) || !std::isfinite(f)) f = 0.f;
  // Accumulate in double: a 4k-wide environment row summed in float loses the small texels.
  std::vector<double> c(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) c[i + 1] = c[i] + double(func_[i]);
  double total = c[n];
  integral_ = float(total / double(n));
  cdf_.resize(n + 1);
  if (total > 0.0) {
    for (size_t i = 0; i <= n; ++i) cdf_[i] = float(c[i] / total);
  } else {
    for (size_t i = 0; i <= n; ++i) cdf_[i] = float(double(i) / double(n));
  }
  cdf_[n] = 1.f;
  // If every weight underflowed to a float integral of 0, fall back to uniform consistently.
  if (!(integral_ > 0.f) && total > 0.0) {
    integral_ = 0.f;
    for (size_t i = 0; i <= n; ++i) cdf_[i] = float(double(i) / double(n));
  }
}

Distribution2D::Distribution2D(std::span<const float> weights, int nu, int nv) {
  NYTR_CHECK(nu > 0 && nv > 0);
  NYTR_CHECK(weights.size() == size_t(nu) * size_t(nv));
  conditional_.reserve(size_t(nv));
  std::vector<float> row_integrals(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    conditional_.emplace_back(weights.subspan(size_t(v) * size_t(nu), size_t(nu)));
    row_integrals[size_t(v)] = conditional_.back().integral();
  }
  marginal_ = Distribution1D(row_integrals);
}

}  // namespace nytr::sampling

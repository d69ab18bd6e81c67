// effector/filter.h — path C's filter: an edge-aware denoiser of the light breakdown, applied to the
// frame before the effect nodes (cached and live alike), so that toon bands, posterize steps and
// shadow tints on a frame of few samples per pixel follow the converged light, not its noise.
//
// The edge-avoiding à-trous wavelet filter of Dammertz, Sewtz, Hanika and Lensch 2010 ("Edge-Avoiding
// À-Trous Wavelet Transform for fast Global Illumination Filtering", HPG 2010): `iterations` passes
// of the 5x5 B3-spline kernel (1/16, 1/4, 3/8, 1/4, 1/16) with holes, the taps 2^k pixels apart in
// pass k, each tap weighted by edge-stopping functions of the guides the frame carries:
//   * object id: taps on another object (or the background) get 0;
//   * normal: max(0, N_p . N_q)^normal_power (as SVGF, Schied et al. 2017);
//   * plane distance: exp(-|N_p . (P_q - P_p)| / (plane_sigma · depth_p)), so a tap off the pixel's
//     tangent plane (a step, a crease) does not blur across it, however far along the plane it is;
//   * albedo: exp(-|a_p - a_q|² / albedo_sigma²) (texture edges);
//   * light: exp(-(Y_p - Y_q)² / (light_sigma_k · (Y_p + Y_q) + ε)²) on the luminance of the current
//     iterate's total light, with light_sigma_k = light_sigma · 2^-k (Dammertz's σ_rt halving), so
//     shadow edges survive once the noise has been averaged away.
// The diffuse parts (direct, indirect, and the unshadowed direct light) are divided by the albedo
// before filtering and multiplied back after, so texture detail is not blurred (demodulation); the
// specular parts, the beauty and the light groups are filtered as they are. Emission, depth, ids,
// normals and albedo are left as they are.
#pragma once

#include "film/effect_frame.h"

namespace nytr::effector {

struct FilterOptions {
  int iterations = 5;
  float normal_power = 64.f;
  float plane_sigma = 0.02f;  // relative to depth
  float albedo_sigma = 0.1f;
  float light_sigma = 0.25f;  // relative luminance difference at pass 0
};

// Filters `frame`'s breakdown (fx.*, beauty, light groups) in place; rows on `threads` threads (0:
// all cores), the result independent of it.
void filter_frame(film::EffectFrame& frame, const FilterOptions& options = {}, int threads = 0);

}  // namespace nytr::effector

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
//   * albedo: exp(-|a_p - a_q|² / albedo_sigma²) (texture edges), only for the layers filtered as
//     they are (specular, beauty, light groups): the diffuse layers are demodulated, so their
//     texture is divided out, and stopping them at albedo edges would only shrink their footprint on
//     a textured surface (a label's letters and stripes) to single texture cells, leaving the
//     low-frequency noise that moves toon-band edges;
//   * light, variance-guided (as SVGF, Schied et al. 2017): exp(-|l_p - l_q| / (light_sigma · σ +
//     light_floor · l)) with l the luminance of the tap's guide in the current iterate, σ its
//     standard deviation and both the larger of p's and q's (so that w_pq = w_qp). The first pass
//     compares the guides blurred over 3x3 on the surface, the later ones the iterate: path-traced
//     noise is skewed (rare bright paths), and weights that compare a pixel's own raw noise
//     down-weight a bright sample everywhere but average it down at its own pixel, so the light
//     lost energy (the 32 spp soda can's ground: indirect light 10 % low; 1 % now). There are
//     three guides, each weighting its own layers: the direct
//     light (direct diffuse and specular, the unshadowed direct light, the light groups; guided by
//     the demodulated direct diffuse light), the indirect light (guided by the demodulated indirect
//     diffuse light) and the beauty. The frame holds no per-pixel sample variance: it is estimated
//     from second differences on the same surface, in the direction along which the guide is
//     smoothest (so neither a gradient nor an edge counts as noise), blurred over 3x3 before use,
//     and carried through the passes (Σ w² var / (Σ w)²). So the nearly noise-free
//     direct light of a point light keeps its shading and shadow edges while the noisy sky and
//     indirect light are averaged over a wide footprint: what a toon ramp thresholds follows the
//     converged light.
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
  float plane_sigma = 0.005f;  // relative to depth
  float albedo_sigma = 0.1f;
  float light_sigma = 2.f;     // in standard deviations of the guide
  float light_floor = 0.005f;  // ... plus this share of the guide's value (noise-free light)
};

// Filters `frame`'s breakdown (fx.*, beauty, light groups) in place; rows on `threads` threads (0:
// all cores), the result independent of it.
void filter_frame(film::EffectFrame& frame, const FilterOptions& options = {}, int threads = 0);

}  // namespace nytr::effector

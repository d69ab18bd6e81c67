// effector/outline.h — image-space outlines (the `outline` node) on whole channel images.
//
// The inputs are the channels nytr-render writes (depth.Z, N.X/Y/Z, IndexOB.X, IndexMA.X), so
// path A (which makes them with its primary rays) and path C, cached (which reads them from the
// EXR) draw the same lines from the same channels.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/big_buffer.h"
#include "core/math.h"
#include "effector/effects.h"

namespace nytr::effector {

// Per-pixel primary-visibility channels, row 0 at the top; depth +inf and ids 0xFFFFFFFF where
// nothing was hit.
struct GBuffer {
  int width = 0, height = 0;
  BigScratch<float> depth;  // scratch: resize() leaves the values to the caller to write
  BigScratch<Vec3> N;
  BigScratch<uint32_t> object_id, material_id;
  void resize(int w, int h);
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

// True when pixels a and b are on two sides of an edge for `params` (outline node definition).
bool is_edge_pair(const GBuffer& g, size_t a, size_t b, const OutlineParams& params);

// Ink coverage per pixel: for a pixel whose material (IndexMA.X) has an outline, clamp01(width - D)
// with D the distance to the nearest edge pixel under that outline's thresholds; 0 elsewhere.
// `outline_of_material[id]` is null for materials without one.
// `threads` bounds the threads the passes use (0: all cores; the tools' --threads).
BigVector<float> outline_coverage(const GBuffer& g, const std::vector<const OutlineParams*>& outline_of_material,
                                  int threads = 0);

// Path C's outline, where a pixel's record holds the means of its samples and the majority ids. A
// silhouette pixel covered about half by each of two objects belongs to either by a coin flip of
// its samples, and so would its ink: at few samples per pixel the outline flickers along
// silhouettes (and never converges there). Here a pixel with a 4-neighbour of another object is
// shared between the two: its ink is c × its own material's ink + (1 − c) × the ink it would get
// as the other object's pixel, c the majority object's share of it (majority_share). The distance
// D of the pixels further in to a silhouette edge pixel e moves with where the silhouette lies in
// e: D = |r − e| + c_e + s − 1, s the share of e's object in e's neighbour across the silhouette;
// and the depth and normal of a silhouette pixel, means over both objects, make no depth or normal
// edge with its own object's pixels. So the ink is continuous in the pixels' coverage and
// converges with the samples. The output is L (1 − weight) + color (color premultiplied by the
// weight).
struct OutlineInk {
  BigVector<float> weight;
  BigVector<Color> color;
};
OutlineInk outline_ink(const GBuffer& g, std::span<const float> alpha,
                       const std::vector<const OutlineParams*>& outline_of_material, int threads = 0);

// The share of silhouette pixel p that its majority object covers, in [1/2, 1], q its 4-neighbour
// of another object, a and b pixels of p's and q's objects one pixel further from the edge (or p
// and q). Against the background it is the pixel's alpha (the share of samples that hit), or 1 −
// alpha on the background's side. Between two surfaces p's depth and normal, means over its
// samples, are c (d_a, N_a) + (1 − c) (d_b, N_b): c by least squares, the depths relative to the
// nearer one; 1 where the two surfaces are too alike to tell (depths within 10 %, normals within
// 6°).
float majority_share(const GBuffer& g, std::span<const float> alpha, size_t p, size_t q, size_t a, size_t b);

}  // namespace nytr::effector

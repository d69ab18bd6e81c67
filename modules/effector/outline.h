// effector/outline.h — image-space outlines (the `outline` node) on whole channel images.
//
// The inputs are the channels nytr-render writes (depth.Z, N.X/Y/Z, IndexOB.X, IndexMA.X), so
// path A (which makes them with its primary rays) and path C, cached (which reads them from the
// EXR) draw the same lines from the same channels.
#pragma once

#include <cstdint>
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

}  // namespace nytr::effector

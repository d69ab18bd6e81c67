// integrators/camera_batch.h — a pixel's camera rays traced together: the rays of up to kSize
// consecutive samples of one pixel start at one point and nearly coincide, so the intersector
// traces them as packets (Embree: eight at a time) before each path goes on alone. The position in
// the pixel is a sampler dimension of its own (Sampler::get_pixel_2d), so computing it ahead of the
// rest of its sample changes nothing. pt and bdpt use it. Internal to the integrators module.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>

#include "integrators/filter.h"
#include "sampling/sampler.h"
#include "world/world.h"

namespace nytr::integrators {

struct CameraBatch {
  static constexpr uint32_t kSize = 16;
  intersect::Ray rays[kSize];
  intersect::Hit hits[kSize];
  uint8_t found[kSize];
  float filter_weights[kSize];  // the pixel filter's sign and normalisation (1 for non-negative filters)

  // Sample `s` of pixel (x, y) in a tile whose samples start at `first` and end before `end`: its
  // index in the batch, after tracing the next batch when `s` opens one. `sampler` is left started
  // at another sample: call start() for `s` after this.
  uint32_t next(const world::World& w, const PixelFilter& filter, sampling::Sampler& sampler, int x, int y, uint32_t s,
                uint32_t first, uint32_t end) {
    const uint32_t b = (s - first) % kSize;
    if (b == 0) {
      const uint32_t n = std::min(kSize, end - s);
      for (uint32_t k = 0; k < n; ++k) {
        sampler.start(IVec2(x, y), s + k);
        rays[k] = w.camera.generate(filter.sample_film(x, y, sampler.get_pixel_2d(), &filter_weights[k]));
      }
      w.intersector->intersect_coherent(std::span(rays, n), std::span(hits, n), std::span(found, n));
    }
    return b;
  }
};

}  // namespace nytr::integrators

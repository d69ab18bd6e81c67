// integrators/integrator.h — the interface every light-transport algorithm implements, and the
// registry that makes them run-time configurable (DESIGN.md §4).
//
// An integrator renders the samples of one tile into a film tile. It must be a pure function of
// (world, tile, sample range): samples come from sampling::Sampler, which depends only on (seed,
// pixel, sample index, dimension), so tiles may run in any order, on any thread or machine.
// Each integrator lives in its own folder (pt/ today; bdpt/, photon/ ... later) and registers here.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::film {
class Film;
}
namespace nytr::world {
struct World;
}

namespace nytr::integrators {

struct Tile {
  int x0, y0, x1, y1;         // pixel rectangle [x0, x1) x [y0, y1)
  uint32_t sample_begin = 0;  // sample indices [begin, end) of every pixel
  uint32_t sample_end = 1;
};

struct TileStats {
  uint64_t camera_samples = 0;
  uint64_t rays = 0;  // every ray traced: camera, bounce and shadow rays
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Adds the tile's samples to `film` (a film covering at least the tile, in world pixel coords).
  virtual void render_tile(const world::World& world, const Tile& tile, film::Film& film, TileStats& stats) const = 0;
  virtual std::string name() const = 0;
};

struct IntegratorInfo {
  std::string name, doc;
  std::function<std::unique_ptr<Integrator>(const world::World&)> make;
};

const std::vector<IntegratorInfo>& integrator_registry();
// Throws UsageError listing the valid names.
std::unique_ptr<Integrator> make_integrator(const std::string& name, const world::World& world);
std::string integrator_names();

}  // namespace nytr::integrators

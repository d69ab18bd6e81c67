// render/render.h — the physical renderer as a library (nytr-render's main only parses and calls).
//
// Runs the integrator's preparation passes through the same pool (on a cluster each pass's tasks
// read the prepared state from a blob: integrators/integrator.h), then cuts the image into tile tasks that go through a
// polatsk pool (DESIGN.md §6). Tile films cover disjoint pixels, so merging them in whatever order
// the results arrive gives the same bits; splats (integrators/splat.h) are summed in fixed point,
// exact in any order. Then writes the multi-channel EXR (§5) and its PNG preview.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/progress.h"
#include "world/world.h"

namespace nytr::film {
class Film;
}
namespace nytr::integrators {
class Integrator;
}

namespace nytr::render {

struct RenderOptions {
  int threads = 0;
  std::string cluster;  // "" = local
  int tile_size = 32;
  // The integrator, configured from the scene before the world was built (integrators::configure);
  // null: render() configures it from world.desc.
  std::shared_ptr<integrators::Integrator> integrator;
};

struct RenderStats {
  double load_seconds = 0, render_seconds = 0;
  double render_cpu_seconds = 0;  // process CPU time (user + system) spent rendering, all threads
  uint64_t camera_samples = 0, rays = 0;
  uint64_t light_paths = 0;  // light subpaths (lt, bdpt)
  uint64_t nonfinite = 0;    // NaN or infinite contributions dropped (and splats out of range)
  int threads = 0;
  // The integrator's preparation passes (integrator.h): how many ran, their tasks, and how many
  // threads of this process ran those tasks; on a cluster, the bytes of prepared state published.
  int preparation_passes = 0;
  uint64_t preparation_tasks = 0;
  int preparation_threads = 0;
  uint64_t state_bytes = 0;
  // Wall and process CPU seconds from the start of render() to the end of the last pass (attach()
  // included), part of render_seconds / render_cpu_seconds (EXR nytr/preparation_seconds, ...).
  double preparation_seconds = 0, preparation_cpu_seconds = 0;
  bool cancelled = false;  // interrupted: the film holds whole tiles only
};

// Renders the world's film with its integrator. `film` must be sized like the world's film.
RenderStats render(const world::World& world, film::Film& film, const RenderOptions& options,
                   const ProgressFn& progress);

// Renders `world` and writes `exr_path` (+ `png_path` when not empty) atomically; on SIGINT/SIGTERM
// the tiles finished so far go to "<stem>.partial.exr" and RuntimeError is thrown.
RenderStats render_to_files(const world::World& world, const std::string& exr_path, const std::string& png_path,
                            const RenderOptions& options, const ProgressFn& progress, double load_seconds);

// Registers the "render.tile" and "render.prepare" polatsk tasks (idempotent).
void register_render_tasks();

}  // namespace nytr::render

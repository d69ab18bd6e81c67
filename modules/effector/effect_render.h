// effector/effect_render.h — path A as a library: loading a scene with effect nodes, rendering it
// with the Whitted tracer through polatsk tasks, and writing the EXR and PNG (nytr-effect's main only
// parses and calls).
//
// Two task batches: "effect.gbuffer" tasks trace the primary rays of a tile and return its depth,
// normal and id channels; the outline coverage is computed on the whole image from them; then
// "effect.tile" tasks trace and shade every camera sample of a tile into a film tile, blending the
// outline in. Samples sit at the same film positions in both batches, so the outline's channels are
// those the EXR gets.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/progress.h"
#include "effector/effects.h"
#include "effector/outline.h"
#include "pbs/graph.h"
#include "world/world.h"

namespace nytr::film {
class Film;
}

namespace nytr::effector {

struct EffectScene {
  std::unique_ptr<world::World> world;
  std::vector<EffectProgram> programs;  // one per world material
};

// Validates every material and replaces the tree of each material whose output is an effector node
// by its physical part (effects.h: physical_tree), which is what build_world compiles; returns the
// parsed graphs of those materials by name. The physical renderer (path B) renders such a scene
// through this: the light without the effects.
std::map<std::string, pbs::Graph> split_effect_materials(scene::SceneDesc& desc);

// split_effect_materials, build_world, and the effector part of every material compiled. Throws
// InputError naming the scene file and JSON path.
EffectScene load_effect_scene(scene::SceneDesc desc, const ProgressFn& progress = {});

struct EffectOptions {
  int threads = 0;
  int spp = 4;        // camera samples per pixel
  int max_depth = 8;  // reflection / refraction bounces
  int tile_size = 32;
  std::string cluster;  // --cluster HOST:PORT: the tiles run on that polatsk cluster ("" = this machine)
};

struct EffectStats {
  double load_seconds = 0, render_seconds = 0;
  uint64_t camera_samples = 0, rays = 0;
  int threads = 0;
};

// Film position of camera sample `s` inside its pixel: an R2 low-discrepancy sequence (Roberts 2018)
// starting at the pixel centre, the same for every pixel.
Vec2 sample_offset(int s);

// Renders into `film` (sized like the scene's film) and returns the G-buffer the outline used.
// Throws polatsk::Cancelled when progress asks to stop.
EffectStats render_effects(const EffectScene& scene, film::Film& film, GBuffer* gbuffer, const EffectOptions& options,
                           const ProgressFn& progress);

// Renders and writes `exr_path` (and `png_path` unless empty) atomically; nothing is written when the
// render fails or is interrupted.
EffectStats render_effects_to_files(const EffectScene& scene, const std::string& exr_path, const std::string& png_path,
                                    const EffectOptions& options, const ProgressFn& progress, double load_seconds);

// Registers the "effect.gbuffer" and "effect.tile" polatsk tasks (idempotent).
void register_effect_tasks();

}  // namespace nytr::effector

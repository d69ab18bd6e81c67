// effector/live.h — path C, live: the physical renderer's tiles run in-process (render.tile polatsk
// tasks) with the light breakdown on, and the effect nodes applied to that in-memory film exactly as
// the cached path applies them to an EXR (README.md, "Path C").
#pragma once

#include <string>

#include "core/progress.h"
#include "effector/effect_render.h"

namespace nytr::effector {

struct LiveOptions {
  int threads = 0;
  int tile_size = 32;
  int spp = 4;          // screen-space effect positions per pixel (as cached's --spp); film.spp is the physical one
  int max_depth = 8;    // mirror and glass bounces followed to the surfaces they show (through_specular.h)
  bool filter = false;  // denoise the breakdown before the effects (effector/filter.h)
  std::string cluster;  // --cluster HOST:PORT: the physical tiles run on that polatsk cluster ("" = here)
};

struct LiveStats {
  double physical_seconds = 0;  // render::render of the world (its film.spp)
  double effect_seconds = 0;    // the film's channels taken and the effects applied
  int threads = 0;
  uint64_t camera_samples = 0, rays = 0;
  uint64_t specular_pixels = 0, light_queries = 0;  // effects seen through mirrors and glass
};

// Renders the physical light of `scene` (whose world must have film.effect_channels on — the tool
// sets it — so the breakdown is rendered) and writes the effected EXR and PNG atomically. Refuses
// (InputError) what the cached path refuses that applies to a live frame: texture-valued effect
// colours. Throws RuntimeError when interrupted (nothing is written).
LiveStats live_to_files(const EffectScene& scene, const std::string& exr_path, const std::string& png_path,
                        const LiveOptions& options, const ProgressFn& progress, double load_seconds);

}  // namespace nytr::effector

// effector/cached.h — path C, cached: the effect nodes re-run on the light breakdown nytr-render
// wrote (`film.effect_channels`), without rendering again (README.md, "Path C").
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "effector/breakdown.h"
#include "effector/effect_render.h"
#include "film/effect_frame.h"
#include "film/film.h"

namespace nytr::effector {

// The physical part of a material tree (JSON): below the chain of effect nodes at the output, the
// nodes reachable through connections (string values naming nodes); unconnected nodes drop out.
// Two frames whose materials differ only in their effect nodes have equal physical parts. Any JSON
// is accepted (a tree that is not one is returned as it is): a cycle ends the walk.
nlohmann::json physical_part(const nlohmann::json& tree);

// The breakdown of pixel `pixel` (row-major index) from the frame (README.md table): fx.*, emission,
// and light.<group> for the frame's groups `group_of[k]` (k = the scene's light-group index).
LightBreakdown breakdown_from_frame(const film::EffectFrame& frame, size_t pixel, const std::vector<int>& group_of);

// For each of the world's light groups its index among the frame's (-1: the frame has none of
// that name): breakdown_from_frame's `group_of`.
std::vector<int> frame_groups(const world::World& world, const film::EffectFrame& frame);

// Refuses (InputError naming `frame_path`) a frame rendered from another scene — one that differs in
// anything but its effect nodes and sampling settings — or of another size, without a light group or
// the breakdown the effects read, and a scene whose effect colours are textures (the frame has no uv).
void check_frame(const EffectScene& scene, const film::EffectFrame& frame, const std::string& frame_path);
// check_frame's two halves: the header (scene, size, channels) and the pixel values (NaN or
// infinity anywhere but an infinite depth: InputError naming the first such pixel); the values
// pass runs rows on `threads` threads (0: all cores).
void check_frame_header(const EffectScene& scene, const film::EffectFrame& frame, const std::string& frame_path);
void check_frame_values(const film::EffectFrame& frame, const std::string& frame_path, int threads = 0);

// Refuses (InputError naming the scene file) effect colours that are textures: a frame, cached or
// live, holds no uv. Part of check_frame; path C live calls it alone.
void check_programs_for_frame(const EffectScene& scene);

// Every material's effects and outline applied to the frame: the effected image, R G B A per pixel
// (row-major from the top; A is the frame's). Screen-space effects are evaluated at `spp` positions
// per pixel. `replaced` (sorted by pixel; path C live's effects seen through mirrors and glass)
// gives some pixels' effected light instead; the outline is drawn over them all the same. Rows run
// in parallel on `threads` threads (0: all cores); the result does not depend on it. With
// `check_values_of` (the frame's path), the values are checked as check_frame_values does, in the
// pass that reads the records first.
struct SpecularReplacement;
BigScratch<float> apply_to_frame(const EffectScene& scene, const film::EffectFrame& frame, int spp, int threads = 0,
                                 const std::vector<SpecularReplacement>* replaced = nullptr,
                                 const std::string* check_values_of = nullptr);

// Writes a path C result (apply_to_frame's image) as an R G B A EXR and, unless `png_path` is empty,
// a PNG, with the scene's header attributes after `attributes` (nytr/renderer, timing, source).
void write_effect_frame(const EffectScene& scene, std::span<const float> rgba, const std::string& exr_path,
                        const std::string& png_path, int spp, const std::vector<film::Film::Attribute>& attributes);

struct CachedStats {
  double read_seconds = 0, effect_seconds = 0, write_seconds = 0;
  double filter_seconds = 0;  // 0 without the filter
};
// read_effect_frame + check_frame + (with `filter`, filter_frame: effector/filter.h) +
// apply_to_frame + the EXR and PNG written atomically.
struct FilterOptions;
CachedStats cached_to_files(const EffectScene& scene, const std::string& frame_path, const std::string& exr_path,
                            const std::string& png_path, int spp, int threads = 0,
                            const FilterOptions* filter = nullptr);

}  // namespace nytr::effector

// effector/cached.h — path C, cached: the effect nodes re-run on the light breakdown nytr-render
// wrote (`film.effect_channels`), without rendering again (README.md, "Path C").
#pragma once

#include <string>

#include "effector/breakdown.h"
#include "effector/effect_render.h"
#include "film/film.h"


namespace nytr::effector {

// The breakdown of pixel `pixel` (row-major index) from the frame's channels (README.md table):
// fx.direct_diffuse ... fx.albedo, emission and light.<group> for `groups` groups.
LightBreakdown breakdown_from_frame(const film::ExrImage& frame, size_t pixel, const std::vector<std::string>& groups);

// Refuses (InputError naming `frame_path`) a frame rendered from another scene — one that differs in
// anything but its effect nodes and sampling settings — or without a channel the effects read, and a
// scene whose effect colours are textures (the frame has no uv).
void check_frame(const EffectScene& scene, const film::ExrImage& frame, const std::string& frame_path);

// Refuses (InputError naming the scene file) effect colours that are textures: a frame, cached or
// live, holds no uv. Part of check_frame; path C live calls it alone.
void check_programs_for_frame(const EffectScene& scene);

// The channels apply_to_frame reads, taken from an in-memory film (path C live) instead of an EXR:
// R G B A, depth.Z, P, N, albedo, direct, indirect, emission, light.<group>, the fx.* layers when the
// film has them, and id.object / id.material (the majority ids) — each the float of the film's
// resolved mean, as write_exr stores it, so the frame equals the film's EXR read back.
film::ExrImage frame_from_film(const film::Film& film);

// Applies every material's effects and outline to the frame into `out` (one sample per pixel with
// the frame's channels); screen-space effects are evaluated at `spp` positions per pixel.
void apply_to_frame(const EffectScene& scene, const film::ExrImage& frame, film::Film& out, int spp);

// Writes a path C result `out` (apply_to_frame's film) as EXR and, unless `png_path` is empty, PNG,
// with the scene's header attributes after `attributes` (nytr/renderer, timing, source).
void write_effect_frame(const EffectScene& scene, const film::Film& out, const std::string& exr_path,
                        const std::string& png_path, int spp, const std::vector<film::Film::Attribute>& attributes);

// check_frame + apply_to_frame + the EXR and PNG written atomically; returns the seconds spent.
double cached_to_files(const EffectScene& scene, const std::string& frame_path, const std::string& exr_path,
                       const std::string& png_path, int spp);

}  // namespace nytr::effector

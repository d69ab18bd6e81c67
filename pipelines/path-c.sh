#!/usr/bin/env bash
# Path C — physical + effector, cached: a scene folder's models through nytr-mesh, then
# nytr-render with the light breakdown (film.effect_channels: the light each effect node reads, per
# pixel), then nytr-effect --physical, which applies the scene's effect nodes to that physically
# computed light. Re-tune the effects afterwards with pipelines/retune.sh, which re-runs only the
# last stage.
#
# Usage: pipelines/path-c.sh [-h|--help] [SCENE_DIR|SCENE.json] [OUT_DIR] [SIZE] [SPP]
#
# Arguments:
#   SCENE_DIR   a folder holding SCENE.json (named like the folder) and the models its objects name
#               as <model>.nyg (as <model>.obj, .ply, .gltf or .glb); or the scene file itself.
#               Default: pipelines/scenes/soda-can.
#   OUT_DIR     where the outputs go (default: out/)
#   SIZE        image size WxH (default: 480x360)
#   SPP         physical samples per pixel (default: 64)
# Environment:
#   RENDER_ARGS extra nytr-render options; EFFECT_ARGS extra nytr-effect options
#   NYTR_BIN    the tools' folder (default: build/bin)
#   FORCE=1     re-runs every stage (otherwise a stage whose output is newer than its inputs and was
#               made by the same command is skipped)
# Outputs: OUT_DIR/<model>.nyg, <scene>-physical.exr/png (the physical frame: path B's image of the
# scene, with the breakdown) and <scene>-c.exr/png (the frame after effects: the effected R G B A;
# the frame's other channels stay in <scene>-physical.exr). Every command is printed before it
# runs. Exit codes: 2 usage, 3 a missing scene or model, else the tools' own.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=path-c
positional 4 "$@"
scene_dir="${args[0]:-$root/pipelines/scenes/soda-can}"
out="${args[1]:-$root/out}"
size="${args[2]:-480x360}"
spp="${args[3]:-64}"
bin="${NYTR_BIN:-$root/build/bin}"
read -r -a render_extra <<< "${RENDER_ARGS:-}"
read -r -a effect_extra <<< "${EFFECT_ARGS:-}"

scene_folder  # scene_dir, name, scene and out, absolute

# Stage 1: models into .nyg files.
scene_models "$scene" "$out"

# Stage 2: the physical frame with the light breakdown.
frame="$out/$name-physical.exr"
deps=("$scene" "$bin/nytr-render" "$scene_dir"/*.png "$out"/*.nyg)
stamped "$frame" "$bin/nytr-render" "$scene" "${sets[@]}" --set film.effect_channels=true --size "$size" --spp "$spp" "${render_extra[@]}" -o "$frame"

# Stage 3: the effect nodes on the physical light (the frame gives the size).
final="$out/$name-c.exr"
deps=("$scene" "$frame" "$bin/nytr-effect" "$scene_dir"/*.png)
stamped "$final" "$bin/nytr-effect" "$scene" "${sets[@]}" "${effect_extra[@]}" --physical "$frame" -o "$final"
echo "path-c: wrote $frame (physical) and $final (with effects), PNG previews beside them" >&2

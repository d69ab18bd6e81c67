#!/usr/bin/env bash
# Path A — effector only: a scene folder's models through nytr-mesh into .nyg files, then
# nytr-effect (Whitted ray tracing + the scene's effect nodes: toon bands, rim, outlines).
#
# Usage: pipelines/path-a.sh [-h|--help] [SCENE_DIR|SCENE.json] [OUT_DIR] [SIZE] [SPP]
#
# Arguments:
#   SCENE_DIR   a folder holding SCENE.json (named like the folder), the models its objects name as
#               <model>.nyg (as <model>.obj, .ply, .gltf or .glb) and their textures; or the scene
#               file itself. Default: pipelines/scenes/soda-can.
#   OUT_DIR     where the outputs go (default: out/)
#   SIZE        image size WxH (default: 480x360)
#   SPP         camera samples per pixel (default: 4)
# Environment:
#   EFFECT_ARGS extra nytr-effect options (e.g. "--set materials.can.nodes.toon.bands=5")
#   NYTR_BIN    the tools' folder (default: build/bin)
#   FORCE=1     re-runs every stage (otherwise a stage whose output is newer than its inputs and was
#               made by the same command is skipped)
# Outputs: OUT_DIR/<model>.nyg for every model the scene names, <scene>-a.exr (multi-channel) and
# <scene>-a.png (preview). Every command is printed before it runs. Exit codes: 2 usage, 3 a
# missing scene or model, else the tools' own.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=path-a
positional 4 "$@"
scene_dir="${args[0]:-$root/pipelines/scenes/soda-can}"
out="${args[1]:-$root/out}"
size="${args[2]:-480x360}"
spp="${args[3]:-4}"
bin="${NYTR_BIN:-$root/build/bin}"
read -r -a extra <<< "${EFFECT_ARGS:-}"

scene_folder  # scene_dir, name, scene and out, absolute

# Stage 1: every model the scene names into a .nyg, and the --set options that point it at them.
scene_models "$scene" "$out"

# Stage 2: the effector render. The command is kept beside the image: other settings make it stale.
exr="$out/$name-a.exr"
effect=("$bin/nytr-effect" "$scene" "${sets[@]}" --size "$size" --spp "$spp" "${extra[@]}" -o "$exr")
deps=("$scene" "$bin/nytr-effect" "$scene_dir"/*.png "$out"/*.nyg)
stamped "$exr" "${effect[@]}"
echo "path-a: wrote $exr and ${exr%.exr}.png" >&2

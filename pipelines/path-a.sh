#!/usr/bin/env bash
# Path A — effector only: the bundled soda can (or any scene) through nytr-mesh into .nyg files,
# then nytr-effect (Whitted ray tracing + the scene's effect nodes: toon bands, rim, outlines).
#
#   pipelines/path-a.sh [SCENE_DIR] [OUT_DIR] [SIZE] [SPP]
#
# SCENE_DIR holds SCENE.json (named like the folder), the OBJ models its objects name as
# <model>.nyg, and their textures; default pipelines/scenes/soda-can. Writes into OUT_DIR (default
# out/): <model>.nyg for every <model>.obj of the folder, then <scene>-a.exr (multi-channel) and
# <scene>-a.png (preview). SIZE is WxH (default 480x360), SPP the camera samples per pixel
# (default 4). Extra nytr-effect options (e.g. --set overrides) go in EFFECT_ARGS. NYTR_BIN points
# at the tools (default: build/bin). A stage whose output is newer than its inputs is skipped (FORCE=1
# re-runs it). Every command is printed before it runs.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scene_dir="${1:-$root/pipelines/scenes/soda-can}"
out="${2:-$root/out}"
size="${3:-480x360}"
spp="${4:-4}"
bin="${NYTR_BIN:-$root/build/bin}"
read -r -a extra <<< "${EFFECT_ARGS:-}"

# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=path-a

scene_folder  # scene_dir, name, scene and out, absolute

# Stage 1: every model of the folder into a .nyg, and the --set options that point the scene at them.
scene_models "$scene_dir" "$out"

# Stage 2: the effector render. The command is kept beside the image: other settings make it stale.
exr="$out/$name-a.exr"
effect=("$bin/nytr-effect" "$scene" "${sets[@]}" --size "$size" --spp "$spp" "${extra[@]}" -o "$exr")
deps=("$scene" "$bin/nytr-effect" "$scene_dir"/*.png "$out"/*.nyg)
stamped "$exr" "${effect[@]}"
echo "path-a: wrote $exr and ${exr%.exr}.png" >&2

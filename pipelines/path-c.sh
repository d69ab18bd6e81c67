#!/usr/bin/env bash
# Path C — physical + effector, cached: the bundled soda can (or any scene folder) through
# nytr-mesh, then nytr-render with the light breakdown (film.effect_channels: the light each effect
# node reads, per pixel), then nytr-effect --physical, which applies the scene's effect nodes to
# that physically computed light. Re-tune the effects afterwards with pipelines/retune.sh, which
# re-runs only the last stage.
#
#   pipelines/path-c.sh [SCENE_DIR] [OUT_DIR] [SIZE] [SPP]
#
# Defaults: pipelines/scenes/soda-can, out/, 480x360, 64 spp. Writes OUT_DIR/<model>.nyg,
# <scene>-physical.exr/png (the physical frame: path B's image of the scene) and <scene>-c.exr/png
# (the frame after effects). NYTR_BIN points at the tools (default: build/bin). A stage whose output
# is newer than its inputs and was made by the same command is skipped (FORCE=1 redoes it); every
# command is printed before it runs.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scene_dir="${1:-$root/pipelines/scenes/soda-can}"
out="${2:-$root/out}"
size="${3:-480x360}"
spp="${4:-64}"
bin="${NYTR_BIN:-$root/build/bin}"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=path-c

scene_folder  # scene_dir, name, scene and out, absolute

# Stage 1: models into .nyg files.
scene_models "$scene_dir" "$out"

# Stage 2: the physical frame with the light breakdown.
frame="$out/$name-physical.exr"
deps=("$scene" "$bin/nytr-render" "$scene_dir"/*.png "$out"/*.nyg)
stamped "$frame" "$bin/nytr-render" "$scene" "${sets[@]}" --set film.effect_channels=true --size "$size" --spp "$spp" -o "$frame"

# Stage 3: the effect nodes on the physical light.
final="$out/$name-c.exr"
deps=("$scene" "$frame" "$bin/nytr-effect" "$scene_dir"/*.png)
stamped "$final" "$bin/nytr-effect" "$scene" "${sets[@]}" --size "$size" --physical "$frame" -o "$final"
echo "path-c: wrote $frame (physical) and $final (with effects), PNG previews beside them" >&2

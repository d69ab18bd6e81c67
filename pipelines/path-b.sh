#!/usr/bin/env bash
# Path B — physical only: a model (OBJ/PLY/glTF) through nytr-mesh into a .nyg, then nytr-render.
#
#   pipelines/path-b.sh [MODEL] [OUT_DIR] [SPP] [SIZE]
#
# Defaults render the bundled Cornell box (pipelines/scenes/cornell-box) at 256x256, 1024 spp into
# out/: out/cornell-box.nyg, out/cornell-box.exr (multi-channel) and out/cornell-box.png (preview).
# The camera comes from CAMERA_POS / CAMERA_LOOK / CAMERA_UP / FOV (the Cornell camera by default;
# for another model set them, or unset CAMERA_POS to let nytr-render frame the model's bounds).
# NYTR_BIN points at the tools (default: build/bin). A stage whose output is newer than its inputs
# is skipped. Every command is printed before it runs.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
model="${1:-$root/pipelines/scenes/cornell-box/cornell-box.obj}"
out="${2:-$root/out}"
spp="${3:-1024}"
size="${4:-256x256}"
bin="${NYTR_BIN:-$root/build/bin}"
CAMERA_POS="${CAMERA_POS-278,273,-800}"
CAMERA_LOOK="${CAMERA_LOOK:-278,273,0}"
CAMERA_UP="${CAMERA_UP:-0,1,0}"
FOV="${FOV:-39.3077}"

# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"

mkdir -p "$out"
name="$(basename "${model%.*}")"
nyg="$out/$name.nyg"
exr="$out/$name.exr"
inputs=("$model")
[[ -f "${model%.*}.mtl" ]] && inputs+=("${model%.*}.mtl")

if newer "$nyg" "${inputs[@]}" "$bin/nytr-mesh"; then
  echo "path-b: $nyg is up to date" >&2
else
  run "$bin/nytr-mesh" "$model" -o "$nyg"
fi

camera=()
if [[ -n "$CAMERA_POS" ]]; then
  camera=(--camera-pos "$CAMERA_POS" --camera-look "$CAMERA_LOOK" --camera-up "$CAMERA_UP" --fov "$FOV")
fi
render=("$bin/nytr-render" "$nyg" "${camera[@]}" --size "$size" --spp "$spp" -o "$exr")
# The command is kept beside the image: other settings make the image stale too.
stamp="$exr.cmd"
if newer "$exr" "$nyg" "$bin/nytr-render" && [[ -f "$stamp" && "$(cat "$stamp")" == "${render[*]}" && "${FORCE:-0}" != 1 ]]; then
  echo "path-b: $exr is up to date (FORCE=1 re-renders)" >&2
else
  run "${render[@]}"
  printf '%s' "${render[*]}" > "$stamp"
fi
echo "path-b: wrote $exr and ${exr%.exr}.png" >&2

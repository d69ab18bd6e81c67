#!/usr/bin/env bash
# Path B — physical only: a model (OBJ/PLY/glTF) through nytr-mesh into a .nyg, then nytr-render.
#
# Usage: pipelines/path-b.sh [-h|--help] [--env FILE.exr|.hdr | --sky] [MODEL] [OUT_DIR] [SPP] [SIZE]
#
# Arguments:
#   MODEL       a model nytr-mesh reads (.obj, .ply, .gltf, .glb) or a .nyg (default: the bundled
#               Cornell box, pipelines/scenes/cornell-box/cornell-box.obj)
#   OUT_DIR     where the outputs go (default: out/)
#   SPP         samples per pixel (default: 1024)
#   SIZE        image size WxH (default: 256x256)
#   --env FILE  light the model with an HDRI (lat-long .exr or .hdr)
#   --sky       light it with a physical daylight sky and sun
# Without --env or --sky, a model without emissive materials is lit by nytr-render's neutral
# default (a grey environment and a key light; it says so on stderr).
# Environment:
#   CAMERA_POS, CAMERA_LOOK, CAMERA_UP (X,Y,Z) and FOV (degrees): the camera. Without CAMERA_POS,
#               nytr-render frames the model from its front (+Z); the bundled Cornell box keeps its
#               own camera.
#   RENDER_ARGS extra nytr-render options (e.g. "--set film.spp=64")
#   NYTR_BIN    the tools' folder (default: build/bin)
#   FORCE=1     re-runs every stage (otherwise a stage whose output is newer than its inputs and was
#               made by the same command is skipped)
# Outputs: OUT_DIR/<model>.nyg, <model>.exr (multi-channel) and <model>.png (preview). Every
# command is printed before it runs. Exit codes: 2 usage, 3 a missing model, else the tools' own.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=path-b
light=() rest=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --env) [[ $# -ge 2 ]] || { echo "path-b: --env needs a file" >&2; exit 2; }
           [[ -f "$2" ]] || { echo "path-b: $2: no such file (--env)" >&2; exit 3; }
           light=(--env "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"); shift 2 ;;
    --sky) light=(--sky); shift ;;
    *) rest+=("$1"); shift ;;
  esac
done
positional 4 "${rest[@]+"${rest[@]}"}"
cornell="$root/pipelines/scenes/cornell-box/cornell-box.obj"
model="${args[0]:-$cornell}"
out="${args[1]:-$root/out}"
spp="${args[2]:-1024}"
size="${args[3]:-256x256}"
bin="${NYTR_BIN:-$root/build/bin}"
read -r -a extra <<< "${RENDER_ARGS:-}"

[[ -f "$model" ]] || { echo "path-b: $model: no such file" >&2; exit 3; }
ext="${model##*.}"
case "${ext,,}" in
  obj|ply|gltf|glb|nyg) ;;
  *) echo "path-b: $model: not a model nytr-mesh reads (.obj, .ply, .gltf, .glb) nor a .nyg" >&2; exit 3 ;;
esac
model="$(cd "$(dirname "$model")" && pwd)/$(basename "$model")"
is_cornell=0; [[ "$model" -ef "$cornell" ]] && is_cornell=1
if [[ -z "${CAMERA_POS+set}" && "$is_cornell" == 1 ]]; then
  CAMERA_POS=278,273,-800 CAMERA_LOOK=278,273,0 CAMERA_UP=0,1,0 FOV=39.3077
fi

mkdir -p "$out"
name="$(basename "${model%.*}")"
exr="$out/$name.exr"
if [[ "${ext,,}" == nyg ]]; then
  nyg="$model"
else
  nyg="$out/$name.nyg"
  mesh_inputs "$model"
  if newer "$nyg" "${inputs[@]}" "$bin/nytr-mesh" && [[ "${FORCE:-0}" != 1 ]]; then
    echo "path-b: $nyg is up to date" >&2
  else
    run "$bin/nytr-mesh" "$model" -o "$nyg"
  fi
fi

camera=()
if [[ -n "${CAMERA_POS:-}" ]]; then
  camera=(--camera-pos "$CAMERA_POS" --camera-look "${CAMERA_LOOK:-0,0,0}" --camera-up "${CAMERA_UP:-0,1,0}")
  [[ -n "${FOV:-}" ]] && camera+=(--fov "$FOV")
elif [[ -n "${FOV:-}" ]]; then
  camera=(--fov "$FOV")
fi
deps=("$nyg" "$bin/nytr-render" "${light[@]:1}")
stamped "$exr" "$bin/nytr-render" "$nyg" "${camera[@]}" "${light[@]}" --size "$size" --spp "$spp" "${extra[@]}" -o "$exr"
echo "path-b: wrote $exr and ${exr%.exr}.png" >&2

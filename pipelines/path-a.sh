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

run() { printf '+ %s\n' "$*" >&2; "$@"; }
# newer OUT IN...: true when OUT exists and is newer than every IN.
newer() {
  local target="$1"; shift
  [[ -e "$target" ]] || return 1
  for f in "$@"; do [[ -e "$f" && "$f" -nt "$target" ]] && return 1; done
  return 0
}

scene_dir="$(cd "$scene_dir" && pwd)"
name="$(basename "$scene_dir")"
scene="$scene_dir/$name.json"
[[ -f "$scene" ]] || { echo "path-a: no scene file $scene" >&2; exit 3; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"

# Stage 1: every model of the folder into a .nyg (its MTL and textures are inputs too).
sets=()
for model in "$scene_dir"/*.obj; do
  base="$(basename "${model%.obj}")"
  nyg="$out/$base.nyg"
  inputs=("$model")
  [[ -f "${model%.obj}.mtl" ]] && inputs+=("${model%.obj}.mtl")
  if newer "$nyg" "${inputs[@]}" "$bin/nytr-mesh" && [[ "${FORCE:-0}" != 1 ]]; then
    echo "path-a: $nyg is up to date" >&2
  else
    run "$bin/nytr-mesh" -q "$model" -o "$nyg"
  fi
done

# The scene names its geometry <model>.nyg beside itself; point those at the built files.
while IFS= read -r line; do sets+=(--set "$line"); done < <(
  python3 - "$scene" "$out" <<'PY'
import json, os, sys
scene, out = sys.argv[1], sys.argv[2]
for i, o in enumerate(json.load(open(scene))["objects"]):
    g = o["geometry"]
    if g.endswith(".nyg") and not os.path.isabs(g):
        print("objects.%d.geometry=%s" % (i, json.dumps(os.path.join(out, os.path.basename(g)))))
PY
)

# Stage 2: the effector render. The command is kept beside the image: other settings make it stale.
exr="$out/$name-a.exr"
effect=("$bin/nytr-effect" "$scene" "${sets[@]}" --size "$size" --spp "$spp" "${extra[@]}" -o "$exr")
stamp="$exr.cmd"
deps=("$scene" "$bin/nytr-effect" "$scene_dir"/*.png "$out"/*.nyg)
if newer "$exr" "${deps[@]}" && [[ -f "$stamp" && "$(cat "$stamp")" == "${effect[*]}" && "${FORCE:-0}" != 1 ]]; then
  echo "path-a: $exr is up to date (FORCE=1 re-renders)" >&2
else
  run "${effect[@]}"
  printf '%s' "${effect[*]}" > "$stamp"
fi
echo "path-a: wrote $exr and ${exr%.exr}.png" >&2

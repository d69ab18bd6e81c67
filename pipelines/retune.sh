#!/usr/bin/env bash
# Re-tune path C: re-run only the effector on a cached physical frame, with new effect parameters.
#
# Usage: pipelines/retune.sh [-h|--help] [SCENE_DIR|SCENE.json] [OUT_DIR] [--set KEY=VALUE ...]
#
# Arguments:
#   SCENE_DIR   the scene folder (or scene file) given to pipelines/path-c.sh (default:
#               pipelines/scenes/soda-can)
#   OUT_DIR     the output folder given to pipelines/path-c.sh (default: out/)
#   --set KEY=VALUE   effect-node overrides, passed to nytr-effect (any number)
# Environment:
#   NYTR_BIN    the tools' folder (default: build/bin)
# Reads OUT_DIR/<scene>-physical.exr (made by pipelines/path-c.sh with the same SCENE_DIR and
# OUT_DIR), and writes OUT_DIR/<scene>-retuned.exr/png at the frame's size; nothing is rendered
# again. Example, five toon bands on the can instead of three:
#
#   pipelines/retune.sh pipelines/scenes/soda-can out --set materials.can.nodes.toon.bands=5
#
# nytr-effect refuses the frame (exit 3) if the overrides change anything but effect nodes. Exit
# codes: 2 usage, 3 no frame or a missing scene, else nytr-effect's.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=retune
overrides=() rest=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --set) [[ $# -ge 2 ]] || { echo "retune: --set needs KEY=VALUE" >&2; exit 2; }
           overrides+=(--set "$2"); shift 2 ;;
    --set=*) overrides+=(--set "${1#--set=}"); shift ;;
    *) rest+=("$1"); shift ;;
  esac
done
positional 2 "${rest[@]+"${rest[@]}"}"
scene_dir="${args[0]:-$root/pipelines/scenes/soda-can}"
out="${args[1]:-$root/out}"
bin="${NYTR_BIN:-$root/build/bin}"

[[ -d "$out" ]] || { echo "retune: no output folder $out (run pipelines/path-c.sh first)" >&2; exit 3; }
scene_folder
frame="$out/$name-physical.exr"
[[ -f "$frame" ]] || { echo "retune: no physical frame $frame (run pipelines/path-c.sh first)" >&2; exit 3; }
scene_models "$scene" "$out"  # up to date after path-c.sh: only the --set options are made
# nytr-effect --physical renders at the frame's size (read from its header).
run "$bin/nytr-effect" "$scene" "${sets[@]}" "${overrides[@]+"${overrides[@]}"}" --physical "$frame" -o "$out/$name-retuned.exr"
echo "retune: wrote $out/$name-retuned.exr and $out/$name-retuned.png" >&2

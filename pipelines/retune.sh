#!/usr/bin/env bash
# Re-tune path C: re-run only the effector on a cached physical frame, with new effect parameters.
#
#   pipelines/retune.sh [SCENE_DIR] [OUT_DIR] [--set KEY=VALUE ...]
#
# Reads OUT_DIR/<scene>-physical.exr (made by pipelines/path-c.sh with the same SCENE_DIR and
# OUT_DIR) and writes OUT_DIR/<scene>-retuned.exr/png; nothing is rendered again. Example, five toon
# bands on the can instead of three:
#
#   pipelines/retune.sh pipelines/scenes/soda-can out --set materials.can.nodes.toon.bands=5
#
# nytr-effect refuses the frame (exit 3) if the overrides change anything but effect nodes.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scene_dir="${1:-$root/pipelines/scenes/soda-can}"
out="${2:-$root/out}"
shift $(( $# < 2 ? $# : 2 ))
bin="${NYTR_BIN:-$root/build/bin}"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=retune

scene_dir="$(cd "$scene_dir" && pwd)"
name="$(basename "$scene_dir")"
scene="$scene_dir/$name.json"
frame="$(cd "$out" && pwd)/$name-physical.exr"
[[ -f "$frame" ]] || { echo "retune: no physical frame $frame (run pipelines/path-c.sh first)" >&2; exit 3; }
out="$(cd "$out" && pwd)"
# The frame's size (the effector renders at it): "OpenEXR WxH" in nytr-info's first line.
size="$("$bin/nytr-info" "$frame" | sed -nE '1s/.*OpenEXR ([0-9]+x[0-9]+).*/\1/p')"
scene_models "$scene_dir" "$out"  # up to date after path-c.sh: only the --set options are made
run "$bin/nytr-effect" "$scene" "${sets[@]}" --size "$size" "$@" --physical "$frame" -o "$out/$name-retuned.exr"
echo "retune: wrote $out/$name-retuned.exr and $out/$name-retuned.png" >&2

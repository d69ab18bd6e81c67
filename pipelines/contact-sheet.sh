#!/usr/bin/env bash
# The three pipeline paths side by side: effector only (path A), physical only (path B) and
# physical + effects (path C) of one scene folder, as one labelled PNG.
#
# Usage: pipelines/contact-sheet.sh [-h|--help] [SCENE_DIR|SCENE.json] [OUT_DIR] [SIZE]
#
# Defaults: pipelines/scenes/soda-can, out/, 480x360. NYTR_BIN points at the tools (default:
# build/bin); FORCE=1 redoes every stage.
# Runs pipelines/path-a.sh and pipelines/path-c.sh (each skips what is up to date; path C's
# physical frame is path B's image of the scene) and writes OUT_DIR/<scene>-sheet.png with
# OpenImageIO's oiiotool.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=contact-sheet
positional 3 "$@"
scene_dir="${args[0]:-$root/pipelines/scenes/soda-can}"
out="${args[1]:-$root/out}"
size="${args[2]:-480x360}"

scene_folder  # checks the scene before the stages run; sets name
"$root/pipelines/path-a.sh" "$scene_dir" "$out" "$size"
"$root/pipelines/path-c.sh" "$scene_dir" "$out" "$size"
sheet="$out/$name-sheet.png"
# Each image gets a caption in a dark band across its top, then the three go in a row.
caption() {  # caption IMAGE TEXT -> oiiotool arguments
  printf '%s\0' "$1" -ch R,G,B --fill:color=0.08,0.08,0.08 "{TOP.width}x30" \
    --text:x=10:y=21:size=18:color=1,1,1:font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf "$2"
}
args=()
while IFS= read -r -d '' a; do args+=("$a"); done < <(
  caption "$out/$name-a.png" "A: effector only (Whitted + effects)"
  caption "$out/$name-physical.png" "B: physical only (path traced)"
  caption "$out/$name-c.png" "C: physical light + effects")
run oiiotool "${args[@]}" --mosaic:pad=6 3x1 -o "$sheet"
echo "contact-sheet: wrote $sheet" >&2

#!/usr/bin/env bash
# Third-party example data for "Rendering your own model" (README.md), into a cache outside the
# repository (none of it is committed):
#
# Usage: scripts/fetch-examples.sh [-h|--help] [DIR]
#
#   DIR  where the files go (default: $NYTR_DATA, else ~/.cache/nytr)
#
# Installs, when missing (scripts/setup.sh --with-examples does it too): Debian's glmark2-data (the Stanford bunny OBJ, in
# /usr/share/glmark2/models/bunny.obj; apt-get, as root) and npm's @pmndrs/assets (512x256 HDRIs
# and GLB models, shipped as base64 data URLs in JavaScript modules), and decodes the HDRIs into
# DIR/hdri/NAME.exr and the models into DIR/models/NAME.glb. Prints DIR on stdout.
set -euo pipefail

case "${1:-}" in -h|--help) sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; exit 0 ;; esac
case "${1:-}" in -*) echo "fetch-examples: unknown option '$1' (see --help)" >&2; exit 2 ;; esac
dir="${1:-${NYTR_DATA:-$HOME/.cache/nytr}}"
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"

if [[ ! -f /usr/share/glmark2/models/bunny.obj ]]; then
  if [[ $(id -u) == 0 ]]; then
    apt-get install -y -q glmark2-data >&2
  else
    echo "fetch-examples: the bunny needs Debian's glmark2-data: sudo apt-get install glmark2-data" >&2
  fi
fi

command -v npm >/dev/null || { echo "fetch-examples: npm is missing (apt-get install npm)" >&2; exit 1; }
pkg="$dir/npm/node_modules/@pmndrs/assets"
if [[ ! -d "$pkg/hdri" ]]; then
  mkdir -p "$dir/npm"
  npm install --prefix "$dir/npm" --no-audit --no-fund --ignore-scripts --silent @pmndrs/assets >&2
fi
# export default 'data:MIME;base64,....' -> the bytes.
decode() {
  local js="$1" target="$2"
  [[ -s "$target" && "$target" -nt "$js" ]] && return 0
  sed -e "s/^export default '[^,]*,//" -e "s/'[; ]*\$//" "$js" | base64 -d > "$target.tmp"
  mv "$target.tmp" "$target"
}
mkdir -p "$dir/hdri" "$dir/models"
for js in "$pkg"/hdri/*.exr.js; do decode "$js" "$dir/hdri/$(basename "${js%.js}")"; done
for js in "$pkg"/models/*.glb.js; do decode "$js" "$dir/models/$(basename "${js%.js}")"; done
echo "$dir"

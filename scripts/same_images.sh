#!/usr/bin/env bash
# Renders a fixed set of images that together use every shade-tree node (the node gallery, path B),
# every effect node the soda can uses (paths A and C) and the Cornell box (quick form), so that a
# refactoring can show it changes no pixel:
#   scripts/same_images.sh render OUT_DIR [BIN_DIR]    (BIN_DIR default build/bin)
#   scripts/same_images.sh compare DIR_A DIR_B         (exit 1 unless every image is bit-identical)
# Small sizes and few samples: a change to any computation still changes pixels.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-}"
case "$mode" in
  render)
    out="$(mkdir -p "$2" && cd "$2" && pwd)"
    bin="$(cd "${3:-$root/build/bin}" && pwd)"
    export NYTR_BIN="$bin"
    "$root/pipelines/gallery.sh" "$out/gallery" 8 240x180 >/dev/null 2>&1
    "$root/pipelines/path-a.sh" "$root/pipelines/scenes/soda-can" "$out/path-a" 160x120 2 >/dev/null 2>&1
    "$root/pipelines/path-c.sh" "$root/pipelines/scenes/soda-can" "$out/path-c" 160x120 2 >/dev/null 2>&1
    # An image environment map (imageio::Image, the lights' importance sampling).
    "$bin/nytr-render" -q "$out/gallery/gallery.json" --spp 4 --size 160x120 -o "$out/gallery-envmap.exr" \
      --set 'lights=[{"type": "environment", "file": "textures/label.png", "scale": 2}]' 2>/dev/null
    "$bin/nytr-mesh" -q "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$out/cornell.nyg"
    "$bin/nytr-render" -q "$out/cornell.nyg" --spp 8 --size 128x128 -o "$out/cornell.exr" 2>/dev/null
    find "$out" -name '*.exr' | sort | sed "s|^$out/||"
    ;;
  compare)
    a="$2" b="$3" bad=0 n=0
    while IFS= read -r f; do
      n=$((n + 1))
      if [[ ! -f "$b/$f" ]]; then
        echo "same_images: $f missing in $b" >&2
        bad=1
      elif ! idiff -q -fail 0 -failpercent 0 -warn 0 "$a/$f" "$b/$f" >/dev/null 2>&1; then
        echo "same_images: $f differs:" >&2
        idiff -fail 0 -warn 0 "$a/$f" "$b/$f" 2>&1 | sed 's/^/  /' >&2 || true
        bad=1
      fi
    done < <(cd "$a" && find . -name '*.exr' | sort)
    [[ $n -gt 0 ]] || { echo "same_images: no images in $a" >&2; exit 1; }
    [[ $bad -eq 0 ]] && echo "same_images: $n images bit-identical" >&2
    exit $bad
    ;;
  *)
    echo "usage: scripts/same_images.sh render OUT_DIR [BIN_DIR] | compare DIR_A DIR_B" >&2
    exit 2
    ;;
esac

#!/bin/sh
# Regenerates the converged Cornell-box reference of cornell_reference_test (tests/render/):
#   tests/render/ref/cornell-64.exr — 64x64, 16384 spp, seed 1000 (about 3 minutes on 2 cores).
# Usage: tests/render/make_reference.sh [BUILD_DIR] [SPP]
# Run it again, and commit the new EXR, whenever the renderer's *expected* image changes (a scene,
# camera or convention change) — never to make a failing comparison pass.
# The scene here must stay identical to the one cornell_reference_test.cpp renders (kRenderArgs).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
spp=${2:-16384}
bin=$build/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/nytr-mesh" -q "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$tmp/cornell.nyg"
mkdir -p "$here/ref"
"$bin/nytr-render" -q "$tmp/cornell.nyg" --camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 \
  --fov 39.3077 --size 64x64 --spp "$spp" --seed 1000 --no-preview -o "$tmp/cornell-64.exr"
mv "$tmp/cornell-64.exr" "$here/ref/cornell-64.exr"
echo "wrote $here/ref/cornell-64.exr ($spp spp)"

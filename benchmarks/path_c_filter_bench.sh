#!/usr/bin/env bash
# Path C's filter (modules/effector/filter.h) against toon-band speckle: the bundled soda can through
# path C at 8, 32 and 128 spp, with and without --filter, each compared with the converged effect
# image (path C on a REF_SPP frame).
#
#   benchmarks/path_c_filter_bench.sh [SIZE=240x180] [REF_SPP=1024] [OUT_DIR=out/bench/filter]
#
# Prints, per spp, the share of pixels off by more than 0.2 (in any of R, G, B; oiiotool --diff
# --fail 0.2) of the physical frame against the reference frame, and of the effected image without
# and with the filter against the reference effect image, plus the filter's time. Goal (issue 15): at
# 32 spp the filtered effect image has no more such pixels than the physical frame.
# The reference is not free of noise where it counts: a toon band's soft edge spans a few per cent
# of light, and at 1024 spp the can's indirect light still varies by several per cent from pixel to
# pixel, so the 1024 spp reference's band edges are themselves off from a 4096 spp one in a few
# pixels (4 of 43 200); REF_SPP=4096 (about four times the reference's render time) is the tighter
# test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
size="${1:-240x180}"
ref_spp="${2:-1024}"
out="${3:-$root/out/bench/filter}"
bin="${NYTR_BIN:-$root/build/bin}"
scene_dir="$root/pipelines/scenes/soda-can"
scene="$scene_dir/soda-can.json"
mkdir -p "$out"
out="$(cd "$out" && pwd)"  # the models' paths below are set from it
NYTR_BIN="$bin" "$root/pipelines/path-c.sh" "$scene_dir" "$out" "$size" 1 > /dev/null 2>&1  # the models
sets=(--set "objects.0.geometry=\"$out/soda-can.nyg\"" --set "objects.1.geometry=\"$out/ground.nyg\"")
frame() {  # frame SPP OUT
  [[ -s "$2" ]] || "$bin/nytr-render" "$scene" "${sets[@]}" --set film.effect_channels=true --size "$size" --spp "$1" \
    -q -o "$2"
}
effect() {  # effect FRAME OUT [--filter]
  local f="$1" o="$2"; shift 2
  "$bin/nytr-effect" "$scene" "${sets[@]}" --physical "$f" -o "$o" "$@" 2>&1 | sed -n 's/.*filter \([0-9.]*\) s.*/\1/p'
}
# Share of pixels over 0.2: oiiotool prints "N pixels (P%) over 0.2".
over() { oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --fail 0.2 --failpercent 100 --diff 2>&1 | sed -nE 's/.*\(([0-9.e+-]+)%\) over 0.2.*/\1/p' | head -1; }
frame "$ref_spp" "$out/ref-frame.exr"
effect "$out/ref-frame.exr" "$out/ref-effect.exr" > /dev/null
printf '%-6s %16s %16s %16s %10s\n' spp "frame > 0.2" "effect > 0.2" "filtered > 0.2" "filter s"
for spp in 8 32 128; do
  frame "$spp" "$out/frame-$spp.exr"
  effect "$out/frame-$spp.exr" "$out/effect-$spp.exr" > /dev/null
  t="$(effect "$out/frame-$spp.exr" "$out/filtered-$spp.exr" --filter)"
  printf '%-6s %15s%% %15s%% %15s%% %10s\n' "$spp" "$(over "$out/frame-$spp.exr" "$out/ref-frame.exr")" \
    "$(over "$out/effect-$spp.exr" "$out/ref-effect.exr")" "$(over "$out/filtered-$spp.exr" "$out/ref-effect.exr")" "$t"
done

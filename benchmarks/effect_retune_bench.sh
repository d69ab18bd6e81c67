#!/usr/bin/env bash
# Path C re-tuning against rendering: the bundled soda can at 1920x1080.
#
#   benchmarks/effect_retune_bench.sh [SPP=64] [OUT_DIR=out/bench/retune]
#
# Renders the physical frame with its light breakdown (nytr-render, SPP samples per pixel), then
# re-tunes it as a user does, with pipelines/retune.sh and a changed effect parameter (the script:
# its up-to-date checks and nytr-effect --physical, which takes the size from the frame's header),
# three times, and prints the wall time of each process, the median re-run, and the ratio. Targets
# (issues 4 and 15): a re-run of at most 1 s and at most 1/50 of the render time.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
spp="${1:-64}"
out="${2:-$root/out/bench/retune}"
bin="${NYTR_BIN:-$root/build/bin}"
scene_dir="$root/pipelines/scenes/soda-can"
mkdir -p "$out"
FORCE=1 "$root/pipelines/path-c.sh" "$scene_dir" "$out" 1920x1080 1 > /dev/null 2>&1  # models + warm caches
sets=(--set "objects.0.geometry=\"$out/soda-can.nyg\"" --set "objects.1.geometry=\"$out/ground.nyg\"")
now() { date +%s.%N; }
t0=$(now)
"$bin/nytr-render" "$scene_dir/soda-can.json" "${sets[@]}" --set film.effect_channels=true --size 1920x1080 \
  --spp "$spp" -q -o "$out/soda-can-physical.exr"
t1=$(now)
render=$(awk "BEGIN {print $t1 - $t0}")
runs=() alone=()
for bands in 4 5 6; do
  t0=$(now)
  NYTR_BIN="$bin" "$root/pipelines/retune.sh" "$scene_dir" "$out" --set materials.can.nodes.toon.bands=$bands \
    2> "$out/retune.log"
  t1=$(now)
  runs+=("$(awk "BEGIN {print $t1 - $t0}")")
  sed -n 's/.*path C cached from [^:]*: /  nytr-effect phases: /p' "$out/retune.log" >&2
  # The same nytr-effect command alone (as retune.sh printed it): the rest is the script's own.
  read -r -a cmd <<< "$(sed -n 's/^+ \(.*nytr-effect .*\)$/\1/p' "$out/retune.log")"
  t0=$(now)
  "${cmd[@]}" -q
  t1=$(now)
  alone+=("$(awk "BEGIN {print $t1 - $t0}")")
done
median=$(printf '%s\n' "${runs[@]}" | sort -g | sed -n 2p)
median_alone=$(printf '%s\n' "${alone[@]}" | sort -g | sed -n 2p)
printf 'render 1920x1080, %s spp:   %8.2f s\n' "$spp" "$render"
printf 'retune.sh (3 runs):           %s s\n' "$(printf '%.2f ' "${runs[@]}")"
printf 'nytr-effect alone (3 runs):   %s s\n' "$(printf '%.2f ' "${alone[@]}")"
printf 're-run median:             %8.2f s   (target <= 1 s; the script itself %.2f s)\n' "$median" \
  "$(awk "BEGIN {print $median - $median_alone}")"
printf 're-run / render:           %8.4f     (target <= 0.02)\n' "$(awk "BEGIN {print $median / $render}")"

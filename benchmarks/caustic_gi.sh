#!/usr/bin/env bash
# Caustics by photons against path tracing at equal CPU time (issue 13, "What it must show").
#
#   benchmarks/caustic_gi.sh [--size N] [--ref-spp N] [--threads N] [--out DIR]
#                            [--passes "8 16 32 64"] [--photons N] [--radius R] [--pm-spp N] [--pm-gather N]
#
# The caustic scene pipelines/scenes/cornell-glass (the Cornell box with a glass sphere and a small
# ceiling light) at --size (default 128), and the caustic region of benchmarks/bdpt_vs_pt.sh (the
# floor under the sphere: pixels x 52-76 %, y 86-95 %).
# 1. A reference: the mean of two bdpt renders at --ref-spp (default 2048, seeds 7 and 8; kept in
#    --out and reused). Its own noise, rmse(seed 7, seed 8) / 2, is printed: no render can score
#    below it (an error E against the reference is √(e² + floor²) for the render's own error e).
# 2. sppm at each pass count of --passes (default "8 16 32 64"), --photons photon paths a pass
#    (default 100000), --radius initial radius (default 5, scene units; 0 is Mitsuba's guess): the
#    convergence curve.
# 3. photon_map at --pm-spp (default 4) with --pm-gather final-gather rays (default 8), photons
#    shot in its preparation pass (200000 global, 100000 caustic).
# 4. pt at equal CPU time with sppm at the most passes and with photon_map: its spp is set from a
#    16-spp calibration run to the other's CPU seconds, corrected once by that render's own seconds
#    per sample, and its RMSE is also scaled to exactly those seconds by MSE ∝ 1 / time (pt is
#    unbiased).
# Every time is the CPU seconds (user + system, all threads) of the whole nytr-render process,
# loading and photon shooting included, from bash's `time` (the machine is shared: wall time is
# not a measure). Each render's RMSE over R, G, B against the reference, over the whole image,
# below the light (rows 22-100 %: without the light's edge pixels) and over the caustic region, and
# at the end the ratios rmse(pt) / rmse(x) at equal time (above 1: x beats pt there). A mosaic of the caustic region (reference, pt, photon_map, sppm at equal
# time) is written to OUT/caustic-crops.png.
#
# Output: one line per render, "integrator setting: cpu X s, rmse whole E1, rmse below the light E2,
# rmse caustic E3".
# Exit: 0 ok, 1 a render failed, 2 usage error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"

size=128
ref_spp=2048
threads="$(nproc)"
out=out/caustic-gi
passes="8 16 32 64"
photons=100000
radius=5
pm_spp=4
pm_gather=8
bin="${NYTR_BIN:-build/bin}"

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
die_usage() { echo "caustic_gi.sh: $*" >&2; usage >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --size) size="${2:?}"; shift 2 ;;
    --ref-spp) ref_spp="${2:?}"; shift 2 ;;
    --threads) threads="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --passes) passes="${2:?}"; shift 2 ;;
    --photons) photons="${2:?}"; shift 2 ;;
    --radius) radius="${2:?}"; shift 2 ;;
    --pm-spp) pm_spp="${2:?}"; shift 2 ;;
    --pm-gather) pm_gather="${2:?}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die_usage "unknown argument $1" ;;
  esac
done
[[ -x "$bin/nytr-render" && -x "$bin/nytr-mesh" ]] || { echo "caustic_gi.sh: build $bin/nytr-render and nytr-mesh first" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "caustic_gi.sh: oiiotool (Debian: openimageio-tools) is needed for the RMSE" >&2; exit 1; }
mkdir -p "$out"

calc() { awk "BEGIN { printf \"%.4g\", $1 }"; }
# RMSE over R, G, B of $1 against $2, optionally over a crop "WxH+X+Y".
rmse() {
  local crop=() ; [[ -n "${3:-}" ]] && crop=(--cut "$3")
  { oiiotool "$1" --ch R,G,B "${crop[@]}" "$2" --ch R,G,B "${crop[@]}" --diff 2>/dev/null || true; } \
    | sed -n 's/.*RMS error = \([0-9.e+-]*\).*/\1/p'
}
# run NAME ARGS...: nytr-render on the scene; prints the process's CPU seconds (user + system).
run() {
  local name="$1"; shift
  local t
  t=$( { TIMEFORMAT='%U %S'; time "$bin/nytr-render" "$out/glass.json" --size "${size}x${size}" --threads "$threads" \
           --no-preview -q -o "$out/$name.exr" "$@" 2> "$out/$name.log" ; } 2>&1 ) || { cat "$out/$name.log" >&2; return 1; }
  awk -v t="$t" 'BEGIN { split(t, a, " "); printf "%.3f", a[1] + a[2] }'
}

"$bin/nytr-mesh" pipelines/scenes/cornell-glass/cornell-glass.obj -o "$out/cornell-glass.nyg" -q
cp pipelines/scenes/cornell-glass/scene.json "$out/glass.json"
x0=$((size * 52 / 100)); x1=$((size * 76 / 100)); y0=$((size * 86 / 100)); y1=$((size * 95 / 100))
caustic="$((x1 - x0))x$((y1 - y0))+$x0+$y0"
# Below the light: rows 22-100 % (the 60 mm light's edge pixels, radiance ~50 half covered, are
# camera noise that only the samples per pixel reduce; they dominate a low-spp image's RMSE).
yb=$((size * 22 / 100)); below="${size}x$((size - yb))+0+$yb"
ref="$out/ref-$size-$ref_spp.exr"
for seed in 7 8; do
  if [[ ! -f "$out/ref-$size-$ref_spp-$seed.exr" ]]; then
    cpu=$(run "ref-$size-$ref_spp-$seed" --integrator bdpt --spp "$ref_spp" --seed "$seed") || exit 1
    echo "reference bdpt $ref_spp spp seed $seed: cpu $cpu s"
  fi
done
oiiotool "$out/ref-$size-$ref_spp-7.exr" --ch R,G,B "$out/ref-$size-$ref_spp-8.exr" --ch R,G,B --add --mulc 0.5 -o "$ref"
echo "reference noise (rmse of its two halves / 2): whole $(calc "$(rmse "$out/ref-$size-$ref_spp-7.exr" \
  "$out/ref-$size-$ref_spp-8.exr") / 2"), caustic $(calc "$(rmse "$out/ref-$size-$ref_spp-7.exr" \
  "$out/ref-$size-$ref_spp-8.exr" "$caustic") / 2")"

report() {  # report NAME LABEL CPU
  local e_all e_c e_b
  e_all=$(rmse "$out/$1.exr" "$ref"); e_c=$(rmse "$out/$1.exr" "$ref" "$caustic"); e_b=$(rmse "$out/$1.exr" "$ref" "$below")
  echo "$2: cpu $3 s, rmse whole $e_all, rmse below the light $e_b, rmse caustic $e_c"
  local v=${1//-/_}
  eval "rmse_all_$v=$e_all; rmse_c_$v=$e_c; rmse_b_$v=$e_b"
}

# ---- sppm: the convergence curve
last=""
for p in $passes; do
  cpu=$(run "sppm-$p" --integrator sppm --set integrator.passes="$p" --set integrator.photons_per_pass="$photons" \
          --set integrator.initial_radius="$radius" --seed 0) || exit 1
  report "sppm-$p" "sppm $p passes x $photons photons" "$cpu"
  last=$p; cpu_sppm=$cpu
done

# ---- photon_map
cpu_pm=$(run pm --integrator photon_map --spp "$pm_spp" --set integrator.gather_rays="$pm_gather" --seed 0) || exit 1
report pm "photon_map $pm_spp spp, $pm_gather gather rays" "$cpu_pm"

# ---- pt at equal CPU time
cpu16=$(run pt-16 --integrator pt --spp 16 --seed 0) || exit 1
report pt-16 "pt 16 spp (calibration)" "$cpu16"
declare -A ratio
for who in sppm pm; do
  target=$cpu_sppm; [[ $who == pm ]] && target=$cpu_pm
  spp=$(awk -v t="$target" -v c="$cpu16" 'BEGIN { s = int(16 * t / c + 0.5); print (s < 1 ? 1 : s) }')
  cpu=$(run "pt-$who" --integrator pt --spp "$spp" --seed 0) || exit 1
  # Once more with the spp corrected by this run's own CPU seconds per sample.
  spp=$(awk -v t="$target" -v c="$cpu" -v s="$spp" 'BEGIN { n = int(s * t / c + 0.5); print (n < 1 ? 1 : n) }')
  cpu=$(run "pt-$who" --integrator pt --spp "$spp" --seed 0) || exit 1
  report "pt-$who" "pt $spp spp (the time of $who)" "$cpu"
  eval "e_pt=\$rmse_c_pt_$who; a_pt=\$rmse_all_pt_$who; b_pt=\$rmse_b_pt_$who"
  # pt's RMSE scaled to exactly the other's CPU seconds (MSE ∝ 1 / time).
  e_pt_t=$(calc "$e_pt * sqrt($cpu / $target)")
  a_pt_t=$(calc "$a_pt * sqrt($cpu / $target)")
  b_pt_t=$(calc "$b_pt * sqrt($cpu / $target)")
  if [[ $who == sppm ]]; then
    eval "e_x=\$rmse_c_sppm_$last; a_x=\$rmse_all_sppm_$last; b_x=\$rmse_b_sppm_$last"
  else
    e_x=$rmse_c_pm; a_x=$rmse_all_pm; b_x=$rmse_b_pm
  fi
  echo "equal time ($target s): rmse(pt) / rmse($who) caustic $(calc "$e_pt_t / $e_x"), below the light $(calc "$b_pt_t / $b_x"), whole $(calc "$a_pt_t / $a_x")"
done

# ---- the caustic region side by side (scaled x4): reference, pt, photon_map, sppm at equal time
crop="$((x1 - x0 + 8))x$((y1 - y0 + 8))+$((x0 - 4))+$((y0 - 4))"
w4=$(((x1 - x0 + 8) * 4)); h4=$(((y1 - y0 + 8) * 4))
imgs=()
for n in "ref-$size-$ref_spp" pt-sppm pm "sppm-$last"; do
  oiiotool "$out/$n.exr" --ch R,G,B --cut "$crop" --resize "${w4}x${h4}" --colorconvert linear sRGB -o "$out/crop-$n.png" 2>/dev/null
  imgs+=("$out/crop-$n.png")
done
oiiotool "${imgs[@]}" --mosaic 1x4 -o "$out/caustic-crops.png" 2>/dev/null
echo "caustic region, top to bottom: reference, pt, photon_map, sppm: $out/caustic-crops.png"
exit 0

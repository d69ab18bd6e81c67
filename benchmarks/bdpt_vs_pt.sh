#!/usr/bin/env bash
# Bidirectional vs unidirectional path tracing: time x MSE against a converged reference.
#
#   benchmarks/bdpt_vs_pt.sh [--size N] [--ref-spp N] [--threads N] [--out DIR] [--spp "A B .."] [--no-cycles]
#   benchmarks/bdpt_vs_pt.sh --before BIN_DIR [--rounds N]      (pt's throughput, A/B)
#
# 1. The caustic scene (pipelines/scenes/cornell-glass: the Cornell box with a glass sphere for the
#    short block and a 60 mm ceiling light): a reference by bdpt at --ref-spp (default 2048; seed
#    7, independent of the compared renders' seed 0), then pt and bdpt at each --spp (default
#    "16 64") and Blender's Cycles (CPU path tracing, benchmarks/cycles_cornell.py with the sphere's
#    material as a sharp Glass BSDF of index 1.5, the same camera, box filter, no clamping, no
#    denoising; skipped by --no-cycles or when `blender` is missing); for each render the CPU seconds of the nytr-render process (its own "cpu" figure,
#    all threads: the machine is shared, wall time is not a measure; Cycles: the CPU seconds of its
#    render call, which includes its scene sync and BVH build), the RMSE of R,G,B against the
#    reference over the whole image and over the caustic region (the floor under the sphere:
#    pixels x 52-76 %, y 86-95 % of the image: the caustic and the shadow around it), and the efficiency 1 / (time x MSE); the ratio
#    bdpt / pt and bdpt / cycles of the efficiencies at the largest spp.
# 2. The plain Cornell box (pipelines/scenes/cornell-box) at 64x64 against
#    tests/render/ref/cornell-64.exr (pt, 16384 spp): the same figures, whole image, for pt, bdpt
#    and Cycles.
# 3. With --before BIN_DIR: pt on the plain Cornell box (256x256, 256 spp) by BIN_DIR/nytr-render
#    and by this tree's, alternating, --rounds times (default 3); prints the process CPU seconds of
#    each run and the median ratio after/before (above 1: this tree is slower).
#
# Output: one line per render, "scene integrator spp: cpu X s, rmse whole E1, rmse caustic E2,
# efficiency F", then the ratios. Exit: 0 ok, 1 a render failed, 2 usage error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"

size=128
ref_spp=2048
spps="16 64"
threads="$(nproc)"
out=out/bdpt-bench
before=""
rounds=3
bin="${NYTR_BIN:-build/bin}"
blender="${BLENDER:-blender}"
cycles=1

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
die_usage() { echo "bdpt_vs_pt.sh: $*" >&2; usage >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --size) size="${2:?}"; shift 2 ;;
    --ref-spp) ref_spp="${2:?}"; shift 2 ;;
    --spp) spps="${2:?}"; shift 2 ;;
    --threads) threads="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --before) before="${2:?}"; shift 2 ;;
    --rounds) rounds="${2:?}"; shift 2 ;;
    --no-cycles) cycles=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die_usage "unknown argument $1" ;;
  esac
done
[[ -x "$bin/nytr-render" && -x "$bin/nytr-mesh" ]] || { echo "bdpt_vs_pt.sh: build $bin/nytr-render and nytr-mesh first" >&2; exit 1; }
mkdir -p "$out"

# CPU seconds nytr-render reports on its last line ("cpu X s").
cpu_of() { sed -n 's/.*; cpu \([0-9.]*\) s.*/\1/p' "$1" | tail -1; }
# RMSE over R, G, B of $1 against $2, optionally over a crop "WxH+X+Y".
rmse() {
  local crop=() ; [[ -n "${3:-}" ]] && crop=(--cut "$3")
  # (oiiotool --diff exits 1 when the images differ, as they do.)
  { oiiotool "$1" --ch R,G,B "${crop[@]}" "$2" --ch R,G,B "${crop[@]}" --diff 2>/dev/null || true; } \
    | sed -n 's/.*RMS error = \([0-9.e+-]*\).*/\1/p'
}
calc() { awk "BEGIN { printf \"%.4g\", $1 }"; }
[[ $cycles -eq 1 ]] && ! command -v "$blender" >/dev/null && { echo "bdpt_vs_pt.sh: '$blender' not found: Cycles skipped" >&2; cycles=0; }
# Cycles: cycles_render OBJ SPP SIZE OUT.exr [cycles_cornell.py options]; prints its render CPU seconds.
cycles_render() {
  local obj="$1" spp="$2" sz="$3" o="$4"; shift 4
  "$blender" -b --factory-startup -t "$threads" --python-exit-code 1 -P benchmarks/cycles_cornell.py -- \
    "$o" "$spp" "$threads" "$sz" "$sz" --obj "$obj" --camera-pos 278,273,-800 --camera-look 278,273,0 \
    --camera-up 0,1,0 --fov 39.3077 "$@" > "${o%.exr}.log" 2>&1 || { tail -n 20 "${o%.exr}.log" >&2; return 1; }
  sed -n 's/^CYCLES_RESULT.*render_cpu_s=\([0-9.]*\).*/\1/p' "${o%.exr}.log"
}

if [[ -n "$before" ]]; then
  [[ -x "$before/nytr-render" ]] || die_usage "--before: $before/nytr-render missing"
  "$bin/nytr-mesh" pipelines/scenes/cornell-box/cornell-box.obj -o "$out/cornell.nyg" -q
  ratios=()
  for ((r = 1; r <= rounds; r++)); do
    for which in before after; do
      b="$bin"; [[ $which == before ]] && b="$before"
      "$b/nytr-render" "$out/cornell.nyg" --camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 \
        --fov 39.3077 --size 256x256 --spp 256 --threads "$threads" -o "$out/ab-$which.exr" --no-preview \
        2> "$out/ab-$which.log"
      eval "cpu_$which=$(cpu_of "$out/ab-$which.log")"
    done
    ratio=$(calc "$cpu_after / $cpu_before")
    ratios+=("$ratio")
    echo "round $r: pt cornell 256x256 256 spp: before cpu $cpu_before s, after cpu $cpu_after s, after/before $ratio"
  done
  median=$(printf '%s\n' "${ratios[@]}" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }')
  echo "median after/before over $rounds rounds: $median"
  exit 0
fi

# ---- 1. caustics
"$bin/nytr-mesh" pipelines/scenes/cornell-glass/cornell-glass.obj -o "$out/cornell-glass.nyg" -q
cp pipelines/scenes/cornell-glass/scene.json "$out/glass.json"
common=(--size "${size}x${size}" --threads "$threads" --no-preview -q)
x0=$((size * 52 / 100)); x1=$((size * 76 / 100)); y0=$((size * 86 / 100)); y1=$((size * 95 / 100))
caustic="$((x1 - x0))x$((y1 - y0))+$x0+$y0"
if [[ ! -f "$out/glass-ref-$size-$ref_spp.exr" ]]; then
  "$bin/nytr-render" "$out/glass.json" "${common[@]}" --integrator bdpt --spp "$ref_spp" --seed 7 \
    -o "$out/glass-ref-$size-$ref_spp.exr" || exit 1
fi
ref="$out/glass-ref-$size-$ref_spp.exr"
declare -A eff
for spp in $spps; do
  for integ in pt bdpt; do
    o="$out/glass-$integ-$spp.exr"
    "$bin/nytr-render" "$out/glass.json" --size "${size}x${size}" --threads "$threads" --no-preview \
      --integrator "$integ" --spp "$spp" --seed 0 -o "$o" 2> "$out/glass-$integ-$spp.log" || exit 1
    cpu=$(cpu_of "$out/glass-$integ-$spp.log")
    e_all=$(rmse "$o" "$ref")
    e_c=$(rmse "$o" "$ref" "$caustic")
    eff[$integ-$spp]=$(calc "1 / ($cpu * $e_all * $e_all)")
    effc=$(calc "1 / ($cpu * $e_c * $e_c)")
    eff[$integ-$spp-c]=$effc
    echo "glass $integ $spp spp: cpu $cpu s, rmse whole $e_all, rmse caustic $e_c, efficiency whole ${eff[$integ-$spp]}, caustic $effc"
  done
  if [[ $cycles -eq 1 ]]; then
    o="$out/glass-cycles-$spp.exr"
    cpu=$(cycles_render pipelines/scenes/cornell-glass/cornell-glass.obj "$spp" "$size" "$o" --glass glass --ior 1.5) || exit 1
    e_all=$(rmse "$o" "$ref")
    e_c=$(rmse "$o" "$ref" "$caustic")
    eff[cycles-$spp]=$(calc "1 / ($cpu * $e_all * $e_all)")
    eff[cycles-$spp-c]=$(calc "1 / ($cpu * $e_c * $e_c)")
    echo "glass cycles $spp spp: cpu $cpu s, rmse whole $e_all, rmse caustic $e_c, efficiency whole ${eff[cycles-$spp]}, caustic ${eff[cycles-$spp-c]}"
  fi
done
last=${spps##* }
echo "glass efficiency ratio bdpt/pt at $last spp: whole $(calc "${eff[bdpt-$last]} / ${eff[pt-$last]}"), caustic $(calc "${eff[bdpt-$last-c]} / ${eff[pt-$last-c]}")"
[[ $cycles -eq 1 ]] && echo "glass efficiency ratio bdpt/cycles at $last spp: whole $(calc "${eff[bdpt-$last]} / ${eff[cycles-$last]}"), caustic $(calc "${eff[bdpt-$last-c]} / ${eff[cycles-$last-c]}")"

# ---- 2. plain Cornell box against the test reference
"$bin/nytr-mesh" pipelines/scenes/cornell-box/cornell-box.obj -o "$out/cornell.nyg" -q
for integ in pt bdpt; do
  o="$out/cornell-$integ.exr"
  "$bin/nytr-render" "$out/cornell.nyg" --camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 \
    --fov 39.3077 --size 64x64 --spp 256 --threads "$threads" --no-preview --integrator "$integ" --seed 0 \
    -o "$o" 2> "$out/cornell-$integ.log" || exit 1
  cpu=$(cpu_of "$out/cornell-$integ.log")
  e=$(rmse "$o" tests/render/ref/cornell-64.exr)
  eff[c-$integ]=$(calc "1 / ($cpu * $e * $e)")
  echo "cornell $integ 256 spp: cpu $cpu s, rmse whole $e, efficiency ${eff[c-$integ]}"
done
if [[ $cycles -eq 1 ]]; then
  o="$out/cornell-cycles.exr"
  cpu=$(cycles_render pipelines/scenes/cornell-box/cornell-box.obj 256 64 "$o") || exit 1
  e=$(rmse "$o" tests/render/ref/cornell-64.exr)
  eff[c-cycles]=$(calc "1 / ($cpu * $e * $e)")
  echo "cornell cycles 256 spp: cpu $cpu s, rmse whole $e, efficiency ${eff[c-cycles]}"
fi
echo "cornell efficiency ratio bdpt/pt: $(calc "${eff[c-bdpt]} / ${eff[c-pt]}")"
[[ $cycles -eq 1 ]] && echo "cornell efficiency ratio bdpt/cycles: $(calc "${eff[c-bdpt]} / ${eff[c-cycles]}"), pt/cycles: $(calc "${eff[c-pt]} / ${eff[c-cycles]}")"
exit 0

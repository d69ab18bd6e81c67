#!/usr/bin/env bash
# Bidirectional vs unidirectional path tracing: time x MSE against a converged reference.
#
#   benchmarks/bdpt_vs_pt.sh [--size N] [--ref-spp N] [--threads N] [--out DIR] [--spp "A B"] [--pt-spp "A B"]
#                            [--seeds K] [--tuned "KEY=V .."] [--no-cycles]
#   benchmarks/bdpt_vs_pt.sh --before BIN_DIR [--rounds N]      (pt's throughput, A/B)
#
# 1. The caustic scene (pipelines/scenes/cornell-glass: the Cornell box with a glass sphere for the
#    short block and a 60 mm ceiling light): a reference, the mean of two bdpt renders at --ref-spp
#    (default 4096; seeds 7 and 8, independent of the compared renders' seeds 0 .. K-1), whose own
#    MSE (a quarter of the two renders' mean squared difference) is subtracted from every score.
#    Then, each over --seeds K seeds (default 4; the caustic region's error is heavy-tailed, a few
#    specular-diffuse-specular fireflies, so one render's MSE is no measure): pt at each of --pt-spp
#    (default "64 256 1024"), bdpt with pbrt's settings and bdpt with --tuned settings (default
#    "light_paths=0.05"; see modules/integrators/README.md) at each of --spp (default "64 256"), and Blender's
#    Cycles (CPU path tracing, benchmarks/cycles_cornell.py with the sphere's material as a sharp
#    Glass BSDF of index 1.5, the same camera, box filter, no clamping, no denoising, its seed the
#    render's; skipped by --no-cycles or when `blender` is missing) at each of --pt-spp. For each:
#    the mean CPU seconds of the nytr-render process (its own "cpu" figure, all threads: the machine
#    is shared, wall time is not a measure; Cycles: the CPU seconds of its render call, which
#    includes its scene sync and BVH build), the mean MSE of R,G,B against the reference over the
#    whole image and over the caustic region (the floor under the sphere: pixels x 52-76 %, y 86-95 %
#    of the image: the caustic, the shadow around it and the sphere's lower rim), and the efficiency
#    1 / (time x MSE). The ratios: each bdpt's best spp against pt's (and Cycles') best spp: with
#    low-discrepancy samples error x time is not constant in the sample count (it falls as
#    stratification resolves the light's edges), so each renderer is scored at its own best.
# 2. The plain Cornell box (pipelines/scenes/cornell-box) at 64x64 against
#    tests/render/ref/cornell-64.exr (pt, 16384 spp): the same figures, whole image, at 256 spp.
# 3. With --before BIN_DIR: pt on the plain Cornell box (256x256, 256 spp) by BIN_DIR/nytr-render
#    and by this tree's, alternating, --rounds times (default 3); prints the process CPU seconds of
#    each run and the median ratio after/before (above 1: this tree is slower).
#
# Output: one line per renderer, "scene renderer spp: cpu X s, rmse whole E1, rmse caustic E2,
# efficiency whole F1, caustic F2" (means over the seeds, RMSE = sqrt of the mean MSE less the
# reference's), then the ratios. Exit: 0 ok, 1 a render failed, 2 usage error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"

size=128
ref_spp=4096
bdpt_spps="64 256"
pt_spps="64 256 1024"
seeds=4
tuned="light_paths=0.05"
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
    --spp) bdpt_spps="${2:?}"; shift 2 ;;
    --pt-spp) pt_spps="${2:?}"; shift 2 ;;
    --seeds) seeds="${2:?}"; shift 2 ;;
    --tuned) tuned="${2:?}"; shift 2 ;;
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
tuned_sets=()
for kv in $tuned; do tuned_sets+=(--set "integrator.$kv"); done
mse() {  # mse IMAGE REF [CROP]: the MSE of R, G, B
  local e; e=$(rmse "$@"); calc "$e * $e"
}
# score NAME SPP: reads "cpu mse_whole mse_caustic" lines on stdin (one per seed); prints the line and
# sets eff_w[NAME-SPP], eff_c[NAME-SPP].
declare -A eff_w eff_c
score() {
  local name="$1" spp="$2" scene="$3"
  read -r cpu mw mc < <(awk -v nw="$noise_w" -v nc="$noise_c" '{ c += $1; w += $2; k += $3; n++ }
    END { w = w / n - nw; k = k / n - nc; if (w <= 0) w = 1e-30; if (k <= 0) k = 1e-30; printf "%.6g %.6g %.6g\n", c / n, w, k }')
  eff_w[$name-$spp]=$(calc "1 / ($cpu * $mw)")
  eff_c[$name-$spp]=$(calc "1 / ($cpu * $mc)")
  if [[ $scene == glass ]]; then
    echo "glass $name $spp spp: cpu $cpu s, rmse whole $(calc "sqrt($mw)"), rmse caustic $(calc "sqrt($mc)"), efficiency whole ${eff_w[$name-$spp]}, caustic ${eff_c[$name-$spp]}"
  else
    echo "cornell $name $spp spp: cpu $cpu s, rmse whole $(calc "sqrt($mw)"), efficiency ${eff_w[$name-$spp]}"
  fi
}
# best NAME "SPPS" w|c: the best efficiency of NAME over the spp list.
best() {
  local b=0 v
  for spp in $2; do
    if [[ $3 == w ]]; then v=${eff_w[$1-$spp]}; else v=${eff_c[$1-$spp]}; fi
    b=$(awk -v a="$b" -v c="$v" 'BEGIN { print (c > a) ? c : a }')
  done
  echo "$b"
}
# nytr NAME SPP SCENE_ARGS...: renders --seeds seeds, prints "cpu mse_whole mse_caustic" per seed.
render_seeds() {
  local name="$1" spp="$2" ref="$3" crop="$4"; shift 4
  for ((k = 0; k < seeds; k++)); do
    local o="$out/$name-$spp-$k.exr"
    "$bin/nytr-render" "$@" --size "${size}x${size}" --threads "$threads" --no-preview --spp "$spp" --seed "$k" \
      -o "$o" 2> "${o%.exr}.log" || { tail -n 5 "${o%.exr}.log" >&2; exit 1; }
    echo "$(cpu_of "${o%.exr}.log") $(mse "$o" "$ref") $(if [[ -n $crop ]]; then mse "$o" "$ref" "$crop"; else echo 0; fi)"
  done
}
cycles_seeds() {
  local obj="$1" spp="$2" ref="$3" crop="$4"; shift 4
  for ((k = 0; k < seeds; k++)); do
    local o="$out/cycles-$(basename "$obj" .obj)-$spp-$k.exr" cpu
    cpu=$(cycles_render "$obj" "$spp" "$size" "$o" --seed "$k" "$@") || exit 1
    echo "$cpu $(mse "$o" "$ref") $(if [[ -n $crop ]]; then mse "$o" "$ref" "$crop"; else echo 0; fi)"
  done
}

"$bin/nytr-mesh" pipelines/scenes/cornell-glass/cornell-glass.obj -o "$out/cornell-glass.nyg" -q
cp pipelines/scenes/cornell-glass/scene.json "$out/glass.json"
x0=$((size * 52 / 100)); x1=$((size * 76 / 100)); y0=$((size * 86 / 100)); y1=$((size * 95 / 100))
caustic="$((x1 - x0))x$((y1 - y0))+$x0+$y0"
for rs in 7 8; do
  r="$out/glass-ref-$size-$ref_spp-$rs.exr"
  [[ -f "$r" ]] || "$bin/nytr-render" "$out/glass.json" --size "${size}x${size}" --threads "$threads" --no-preview -q \
    --integrator bdpt "${tuned_sets[@]}" --spp "$ref_spp" --seed "$rs" -o "$r" || exit 1
done
ref="$out/glass-ref-$size-$ref_spp.exr"
oiiotool "$out/glass-ref-$size-$ref_spp-7.exr" --ch R,G,B "$out/glass-ref-$size-$ref_spp-8.exr" --ch R,G,B --add \
  --mulc 0.5 -o "$ref"
# The mean of two independent renders has a quarter of their squared difference's mean as its MSE.
noise_w=$(calc "$(mse "$out/glass-ref-$size-$ref_spp-7.exr" "$out/glass-ref-$size-$ref_spp-8.exr") / 4")
noise_c=$(calc "$(mse "$out/glass-ref-$size-$ref_spp-7.exr" "$out/glass-ref-$size-$ref_spp-8.exr" "$caustic") / 4")
echo "glass reference: mean of 2 bdpt renders at $ref_spp spp; its own rmse whole $(calc "sqrt($noise_w)"), caustic $(calc "sqrt($noise_c)") (subtracted)"
for spp in $pt_spps; do
  lines=$(render_seeds pt "$spp" "$ref" "$caustic" "$out/glass.json" --integrator pt) || exit 1
  score pt "$spp" glass <<< "$lines"
done
for spp in $bdpt_spps; do
  lines=$(render_seeds bdpt "$spp" "$ref" "$caustic" "$out/glass.json" --integrator bdpt) || exit 1
  score bdpt "$spp" glass <<< "$lines"
  lines=$(render_seeds bdpt-tuned "$spp" "$ref" "$caustic" "$out/glass.json" --integrator bdpt "${tuned_sets[@]}") || exit 1
  score "bdpt-tuned" "$spp" glass <<< "$lines"
done
if [[ $cycles -eq 1 ]]; then
  for spp in $pt_spps; do
    lines=$(cycles_seeds pipelines/scenes/cornell-glass/cornell-glass.obj "$spp" "$ref" "$caustic" --glass glass --ior 1.5) || exit 1
    score cycles "$spp" glass <<< "$lines"
  done
fi
for b in bdpt bdpt-tuned; do
  bw=$(best "$b" "$bdpt_spps" w) bc=$(best "$b" "$bdpt_spps" c)
  echo "glass efficiency ratio $b/pt (best of $bdpt_spps spp against pt's best of $pt_spps): whole $(calc "$bw / $(best pt "$pt_spps" w)"), caustic $(calc "$bc / $(best pt "$pt_spps" c)")"
  [[ $cycles -eq 1 ]] && echo "glass efficiency ratio $b/cycles (Cycles' best): whole $(calc "$bw / $(best cycles "$pt_spps" w)"), caustic $(calc "$bc / $(best cycles "$pt_spps" c)")"
done

# ---- 2. plain Cornell box against the test reference
size=64
noise_w=0 noise_c=0  # the reference's 16384 spp: its MSE is under 2 % of a 256-spp render's
"$bin/nytr-mesh" pipelines/scenes/cornell-box/cornell-box.obj -o "$out/cornell.nyg" -q
view=(--camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 --fov 39.3077)
cref=tests/render/ref/cornell-64.exr
lines=$(render_seeds c-pt 256 "$cref" "" "$out/cornell.nyg" "${view[@]}" --integrator pt) || exit 1
score pt 256 cornell <<< "$lines"
lines=$(render_seeds c-bdpt 256 "$cref" "" "$out/cornell.nyg" "${view[@]}" --integrator bdpt) || exit 1
score bdpt 256 cornell <<< "$lines"
lines=$(render_seeds c-bdpt-tuned 256 "$cref" "" "$out/cornell.nyg" "${view[@]}" --integrator bdpt "${tuned_sets[@]}") || exit 1
score bdpt-tuned 256 cornell <<< "$lines"
if [[ $cycles -eq 1 ]]; then
  lines=$(cycles_seeds pipelines/scenes/cornell-box/cornell-box.obj 256 "$cref" "") || exit 1
  score cycles 256 cornell <<< "$lines"
fi
for b in bdpt bdpt-tuned; do
  echo "cornell efficiency ratio $b/pt: $(calc "${eff_w[$b-256]} / ${eff_w[pt-256]}")"
  [[ $cycles -eq 1 ]] && echo "cornell efficiency ratio $b/cycles: $(calc "${eff_w[$b-256]} / ${eff_w[cycles-256]}")"
done
[[ $cycles -eq 1 ]] && echo "cornell efficiency ratio pt/cycles: $(calc "${eff_w[pt-256]} / ${eff_w[cycles-256]}")"
exit 0

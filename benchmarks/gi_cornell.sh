#!/usr/bin/env bash
# Irradiance caching on the Cornell box: nytr irrcache vs nytr PT at equal time, vs POV-Ray 3.7's
# radiosity (Debian's povray) to the same error, and baking with 1 vs 2 threads; one script, one
# machine, side by side.
#
#   benchmarks/gi_cornell.sh [--size WxH] [--out DIR] [--reference-spp N] [--no-povray]
#
# Every figure is the whole tool process as a user runs it (wall seconds and CPU seconds; the cores
# are shared, so CPU seconds are the steadier measure) and the RMSE over R,G,B against one
# converged reference (nytr PT at --reference-spp, 16384 by default, seed 7; made once and kept in
# OUT/reference.exr). Equal time is real: the budget is the CPU time of the PT run at 256 spp, and
# each irrcache setting renders at the spp that fills what its bake left of that budget (the cost
# per sample from its 16- and 64-spp runs); PT's RMSE at irrcache's actual total is read off PT's
# log-log curve (4 ... 1024 spp). Printed (stdout):
#   reference: ...
#   irrcache a=A M=M: bake W s (C cpu s, R records), render 16 spp W s (C cpu s), total W s (C cpu s), rmse E
#   pt spp=N: W s (C cpu s), rmse E                                 (the convergence curve of PT)
#   equal time a=A M=M spp=S: bake+render C cpu s (budget B); rmse E; pt rmse E' at C cpu s; ratio E'/E
#   photons ...: the same with final gathering over a photon map (nytr-photons, then --photons)
#   povray count=N: W s (C cpu s), rmse E
#   to povray's rmse: irrcache a=A in T s: time ratio povray/nytr R (wall) R' (cpu)
#   bake threads 1: W s, R records/s; threads 2: W s, R records/s; speed-up S
# Images: OUT/*.exr and the .png previews nytr-render writes beside them (the README's come from here). Exit 0, 1 a run failed, 2 usage.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
size=128x128
out="$root/out/bench-gi"
ref_spp=16384
do_povray=1
bin="${NYTR_BIN:-$root/build/bin}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --size) size="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --reference-spp) ref_spp="${2:?}"; shift 2 ;;
    --no-povray) do_povray=0; shift ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "gi_cornell.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
scene="$root/pipelines/scenes/cornell-gi/cornell-gi.json"
obj="$root/pipelines/scenes/cornell-box/cornell-box.obj"
nyg="$out/cornell-box.nyg"
"$bin/nytr-mesh" -q "$obj" -o "$nyg"
common=("$scene" --set "objects.0.geometry=\"$nyg\"" --size "$size")
pt=(--set 'integrator={"type":"pt"}')  # the scene's integrator block is irrcache's
# fit CPU16 CPU64: the fixed and per-sample CPU cost of a render from its 16- and 64-spp runs.
fit() { awk -v a="$1" -v b="$2" 'BEGIN { c1 = (b - a) / 48; c0 = a - 16 * c1; if (c0 < 0) c0 = 0; printf "%.6f %.6f", c0, c1 }'; }
add() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a + b }'; }

# timed LOG CMD...: runs CMD (output to LOG); sets wall and cpu (user + sys of the process).
timed() {
  local log="$1"; shift
  local TIMEFORMAT='%R %U %S' t
  t="$( { time "$@" > "$log" 2>&1; } 2>&1 )" || { echo "gi_cornell.sh: failed: $* (see $log)" >&2; exit 1; }
  read -r wall u s <<< "$t"
  cpu="$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.3f", u + s }')"
}
rmse() {  # image reference -> RMS error over R,G,B
  { oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --diff 2>&1 || true; } \
    | awk '/RMS error/ { e = $NF } /^PASS/ && e == "" { e = 0 } END { print (e == "" ? "n/a" : e) }'
}

ref="$out/reference.exr"
if [[ ! -f "$ref" ]]; then
  timed "$out/reference.log" "$bin/nytr-render" "${common[@]}" "${pt[@]}" --spp "$ref_spp" --seed 7 -o "$ref"
  echo "reference: nytr pt $ref_spp spp, $wall s (made now)"
else
  echo "reference: $ref (kept)"
fi

# ---- path tracing: the curve ----
pt_t=(); pt_e=()
for spp in 4 16 64 256 1024; do
  timed "$out/pt-$spp.log" "$bin/nytr-render" "${common[@]}" "${pt[@]}" --spp "$spp" -o "$out/pt-$spp.exr"
  e="$(rmse "$out/pt-$spp.exr" "$ref")"
  pt_t+=("$cpu"); pt_e+=("$e")
  [[ $spp == 256 ]] && { budget=$cpu; pt256_e=$e; }
  echo "pt spp=$spp: $wall s ($cpu cpu s), rmse $e"
done

# PT's RMSE at a given CPU time, interpolated on the log-log curve (extrapolated as 1/sqrt(t)).
pt_at() {
  awk -v T="$1" -v ts="${pt_t[*]}" -v es="${pt_e[*]}" 'BEGIN {
    n = split(ts, t, " "); split(es, e, " ");
    if (T <= t[1]) { print e[1] * sqrt(t[1] / T); exit }
    for (i = 1; i < n; ++i) if (T <= t[i+1]) {
      f = (log(T) - log(t[i])) / (log(t[i+1]) - log(t[i]));
      print exp(log(e[i]) + f * (log(e[i+1]) - log(e[i]))); exit }
    print e[n] * sqrt(t[n] / T) }'
}

# ---- irradiance cache, several accuracies (the convergence of the cache) ----
# run_cache LABEL BAKE-ARGS...: bakes, renders at 16 and 64 spp, then at the spp that fills the budget.
declare -A ic_total ic_rmse ic_cpu ic_wall ic_bake_w ic_bake_c
run_cache() {
  local label="$1" a="$2"; shift 2
  local cache="$out/irrcache-$label.nyi"
  timed "$out/bake-$label.log" "$bin/nytr-irradiance" "${common[@]}" --accuracy "$a" "$@" -o "$cache"
  local bw bc
  bw="$(add "$wall" "$pre_wall")"; bc="$(add "$cpu" "$pre_cpu")"  # + the photons the bake read, if any
  local records
  records="$(awk '/records in/ { for (i = 1; i <= NF; ++i) if ($(i+1) == "records") print $i }' "$out/bake-$label.log" | head -1)"
  local ind="integrator.indirect={\"type\":\"irradiance_cache\",\"file\":\"$cache\",\"accuracy\":$a}"
  local c16 c64 w16
  timed "$out/render-$label-16.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=irrcache --set "$ind" \
    --spp 16 -o "$out/irrcache-$label.exr"
  c16=$cpu; w16=$wall
  ic_total[$label]="$(add "$bw" "$w16")"; ic_cpu[$label]="$(add "$bc" "$c16")"
  ic_rmse[$label]="$(rmse "$out/irrcache-$label.exr" "$ref")"
  ic_bake_w[$label]=$bw; ic_bake_c[$label]=$bc
  echo "irrcache $label: bake $bw s ($bc cpu s, ${records:-?} records), render 16 spp $w16 s ($c16 cpu s)," \
       "total ${ic_total[$label]} s (${ic_cpu[$label]} cpu s), rmse ${ic_rmse[$label]}"
  timed "$out/render-$label-64.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=irrcache --set "$ind" \
    --spp 64 -o "$out/irrcache-$label-64.exr"
  c64=$cpu
  local c0 c1 spp
  read -r c0 c1 <<< "$(fit "$c16" "$c64")"
  # A power of two: the sampler's samples of a pixel are a (0,m,2)-net only then (a few samples past
  # one cost more error than they remove), so irrcache stops at or under the budget.
  spp="$(awk -v B="$budget" -v b="$bc" -v c0="$c0" -v c1="$c1" 'BEGIN { s = int((B - b - c0) / c1); p = 0
    if (s >= 1) { p = 1; while (2 * p <= s) p *= 2 } print p }')"
  if [[ $spp == 0 ]]; then
    echo "equal time $label: the bake alone ($bc cpu s) exceeds the budget ($budget cpu s)"
    return
  fi
  timed "$out/render-$label-eq.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=irrcache --set "$ind" \
    --spp "$spp" -o "$out/irrcache-$label-eq.exr"
  local tot e pe
  tot="$(add "$bc" "$cpu")"
  e="$(rmse "$out/irrcache-$label-eq.exr" "$ref")"
  pe="$(pt_at "$tot")"
  echo "equal time $label spp=$spp: bake+render $tot cpu s (budget $budget: pt 256 spp, rmse $pt256_e);" \
       "rmse $e; pt rmse $pe at $tot cpu s; ratio $(awk -v p="$pe" -v i="$e" 'BEGIN { printf "%.2f", p / i }')"
}
configs=("1.0 6" "0.5 10" "0.25 16" "0.15 24")
labels=()
pre_wall=0; pre_cpu=0
for c in "${configs[@]}"; do
  read -r a m <<< "$c"
  run_cache "a$a-M$m" "$a" --theta-samples "$m"
  labels+=("a$a-M$m")
done

# ---- final gathering over a photon map: photons -> cache -> render ----
timed "$out/photons.log" "$bin/nytr-photons" "$scene" --set "objects.0.geometry=\"$nyg\"" --photons 200000 \
  --caustic-photons 0 -o "$out/global.nyp"
ph_wall=$wall; ph_cpu=$cpu
echo "photons: 200000 global photons, $ph_wall s ($ph_cpu cpu s)"
pre_wall=$ph_wall; pre_cpu=$ph_cpu  # the shooting is part of the cache's time
run_cache "photons-a0.5-M6" 0.5 --theta-samples 6 --photons "$out/global.nyp"
labels+=("photons-a0.5-M6")
pre_wall=0; pre_cpu=0

# ---- POV-Ray radiosity ----
if [[ $do_povray == 1 ]]; then
  command -v povray > /dev/null || { echo "gi_cornell.sh: povray not found (apt-get install povray)" >&2; exit 1; }
  w="${size%x*}"; h="${size#*x}"
  python3 "$here/gi/obj_to_pov.py" "$obj" "$out/cornell.pov" --camera 278,273,-800 --look 278,273,0 --fov 39.3077 \
    --count 400 --error-bound 0.5 --recursion 4 --pretrace-end 0.01
  timed "$out/povray.log" povray -D "+I$out/cornell.pov" "+O$out/povray.exr" +FE "+W$w" "+H$h" File_Gamma=1.0 +A0.05 +AM2 +R2
  pov_wall=$wall; pov_cpu=$cpu
  pov_e="$(rmse "$out/povray.exr" "$ref")"
  echo "povray count=400 error_bound=0.5: $pov_wall s ($pov_cpu cpu s), rmse $pov_e"
  # The cheapest cache rendered at fewer samples too: the cheapest run to POV-Ray's error.
  l0="${labels[0]}"
  for spp in 1 2 4 8; do
    l="$l0-spp$spp"
    timed "$out/render-$l.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=irrcache \
      --set "integrator.indirect={\"type\":\"irradiance_cache\",\"file\":\"$out/irrcache-$l0.nyi\",\"accuracy\":1.0}" \
      --spp "$spp" -o "$out/irrcache-$l.exr"
    ic_total[$l]="$(add "${ic_bake_w[$l0]}" "$wall")"; ic_cpu[$l]="$(add "${ic_bake_c[$l0]}" "$cpu")"
    ic_rmse[$l]="$(rmse "$out/irrcache-$l.exr" "$ref")"
    echo "irrcache $l0 at $spp spp: total ${ic_total[$l]} s (${ic_cpu[$l]} cpu s), rmse ${ic_rmse[$l]}"
    labels+=("$l")
  done
  best=""
  for l in "${labels[@]}"; do
    if awk -v e="${ic_rmse[$l]}" -v p="$pov_e" 'BEGIN { exit !(e <= p) }'; then
      if [[ -z "$best" ]] || awk -v x="${ic_cpu[$l]}" -v y="${ic_cpu[$best]}" 'BEGIN { exit !(x < y) }'; then best=$l; fi
    fi
  done
  if [[ -n "$best" ]]; then
    echo "to povray's rmse: irrcache $best (rmse ${ic_rmse[$best]}) in ${ic_total[$best]} s (${ic_cpu[$best]} cpu s):" \
         "time ratio povray/nytr $(awk -v p="$pov_wall" -v n="${ic_total[$best]}" 'BEGIN { printf "%.1f", p / n }') (wall)" \
         "$(awk -v p="$pov_cpu" -v n="${ic_cpu[$best]}" 'BEGIN { printf "%.1f", p / n }') (cpu)"
  else
    echo "to povray's rmse: no irrcache setting reached rmse $pov_e"
  fi
fi

# ---- baking in parallel ----
for t in 1 2; do
  timed "$out/bake-threads-$t.log" "$bin/nytr-irradiance" "${common[@]}" --accuracy 0.25 --threads "$t" -o "$out/threads-$t.nyi"
  rps="$(awk '/records in/ { for (i = 1; i <= NF; ++i) if ($i ~ /records\/s/) { gsub(/\(/, "", $(i-1)); print $(i-1) } }' "$out/bake-threads-$t.log")"
  eval "w$t=$wall; r$t=$rps"
done
cmp -s "$out/threads-1.nyi" "$out/threads-2.nyi" && same=identical || same=DIFFERENT
echo "bake threads 1: $w1 s, $r1 records/s; threads 2: $w2 s, $r2 records/s; speed-up" \
     "$(awk -v a="$r1" -v b="$r2" 'BEGIN { printf "%.2f", b / a }'); files $same"


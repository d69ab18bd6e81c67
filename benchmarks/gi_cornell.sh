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
# OUT/reference.exr). Printed (stdout):
#   reference: ...
#   irrcache a=A M=M: bake W s (C cpu s, R records), render W s (C cpu s), total W s, rmse E
#   pt spp=N: W s (C cpu s), rmse E                                 (the convergence curve of PT)
#   equal time: irrcache rmse E at T s; pt rmse E' (log-log interpolated at T s); ratio E'/E
#   povray count=N: W s (C cpu s), rmse E
#   to povray's rmse: irrcache a=A in T s: time ratio povray/nytr R (wall) R' (cpu)
#   bake threads 1: W s, R records/s; threads 2: W s, R records/s; speed-up S
# Images: OUT/*.exr and .png (the README's previews come from here). Exit 0, 1 a run failed, 2 usage.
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
  timed "$out/reference.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=pt --spp "$ref_spp" --seed 7 -o "$ref"
  echo "reference: nytr pt $ref_spp spp, $wall s (made now)"
else
  echo "reference: $ref (kept)"
fi

# ---- irradiance cache, several accuracies (the convergence of the cache) ----
declare -A ic_total ic_rmse ic_cpu
configs=("1.0 6" "0.5 10" "0.25 16" "0.15 24")
for c in "${configs[@]}"; do
  read -r a m <<< "$c"
  key="$a"
  cache="$out/irrcache-$a.nyi"
  timed "$out/bake-$a.log" "$bin/nytr-irradiance" "${common[@]}" --accuracy "$a" --theta-samples "$m" -o "$cache"
  bw=$wall; bc=$cpu
  records="$(awk '/records in/ { for (i = 1; i <= NF; ++i) if ($(i+1) == "records") print $i }' "$out/bake-$a.log" | head -1)"
  timed "$out/render-$a.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=irrcache \
    --set "integrator.indirect={\"type\":\"irradiance_cache\",\"file\":\"$cache\",\"accuracy\":$a}" --spp 16 \
    -o "$out/irrcache-$a.exr"
  ic_total[$key]="$(awk -v a="$bw" -v b="$wall" 'BEGIN { printf "%.3f", a + b }')"
  ic_cpu[$key]="$(awk -v a="$bc" -v b="$cpu" 'BEGIN { printf "%.3f", a + b }')"
  ic_rmse[$key]="$(rmse "$out/irrcache-$a.exr" "$ref")"
  echo "irrcache a=$a M=$m: bake $bw s ($bc cpu s, ${records:-?} records), render $wall s ($cpu cpu s)," \
       "total ${ic_total[$key]} s (${ic_cpu[$key]} cpu s), rmse ${ic_rmse[$key]}"
done

# ---- path tracing: the curve ----
pt_t=(); pt_e=()
for spp in 4 16 64 256; do
  timed "$out/pt-$spp.log" "$bin/nytr-render" "${common[@]}" --set integrator.type=pt --spp "$spp" -o "$out/pt-$spp.exr"
  e="$(rmse "$out/pt-$spp.exr" "$ref")"
  pt_t+=("$cpu"); pt_e+=("$e")
  echo "pt spp=$spp: $wall s ($cpu cpu s), rmse $e"
done

# PT's RMSE at a given CPU time, interpolated on the log-log curve (clamped to its ends).
pt_at() {
  awk -v T="$1" -v ts="${pt_t[*]}" -v es="${pt_e[*]}" 'BEGIN {
    n = split(ts, t, " "); split(es, e, " ");
    if (T <= t[1]) { print e[1] * sqrt(t[1] / T); exit }
    for (i = 1; i < n; ++i) if (T <= t[i+1]) {
      f = (log(T) - log(t[i])) / (log(t[i+1]) - log(t[i]));
      print exp(log(e[i]) + f * (log(e[i+1]) - log(e[i]))); exit }
    print e[n] * sqrt(t[n] / T) }'
}
a=0.25
pe="$(pt_at "${ic_cpu[$a]}")"
echo "equal time: irrcache a=$a rmse ${ic_rmse[$a]} at ${ic_cpu[$a]} cpu s; pt rmse $pe at the same cpu time;" \
     "ratio $(awk -v p="$pe" -v i="${ic_rmse[$a]}" 'BEGIN { printf "%.2f", p / i }')"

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
  best=""
  for c in "${configs[@]}"; do
    read -r a m <<< "$c"
    if awk -v e="${ic_rmse[$a]}" -v p="$pov_e" 'BEGIN { exit !(e <= p) }'; then
      if [[ -z "$best" ]] || awk -v x="${ic_cpu[$a]}" -v y="${ic_cpu[$best]}" 'BEGIN { exit !(x < y) }'; then best=$a; fi
    fi
  done
  if [[ -n "$best" ]]; then
    echo "to povray's rmse: irrcache a=$best (rmse ${ic_rmse[$best]}) in ${ic_total[$best]} s (${ic_cpu[$best]} cpu s):" \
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

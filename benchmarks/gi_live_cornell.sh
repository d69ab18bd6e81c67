#!/usr/bin/env bash
# Path C live over the irradiance cache on the Cornell box: `nytr-effect --live` with the irrcache
# integrator (nytr-irradiance's bake + the live process) against `nytr-effect --live` with pt, at
# equal CPU time; one script, one machine, side by side.
#
#   benchmarks/gi_live_cornell.sh [--size WxH] [--out DIR] [--reference-spp N]
#
# Every figure is the whole tool process as a user runs it (wall and CPU seconds, user + system;
# the cores are shared, so CPU seconds are the steadier measure) and the RMSE over R,G,B of the
# live image against one converged reference (nytr-render pt at --reference-spp, 4096 by default,
# seed 7; kept in OUT/reference.exr). The Cornell box has no effect nodes, so the live image is the
# physical beauty rebuilt from the light breakdown, and the comparison is the physical part's.
# Equal time as in gi_cornell.sh: the budget is the CPU time of pt live at 256 spp; each cache
# renders live at the largest power-of-two film.spp that fits what its bake left of the budget (the
# cost per sample fitted from its 16- and 64-spp live runs); PT's RMSE at the cache's actual total
# is read off pt live's log-log curve (16 ... 1024 spp). Printed (stdout):
#   pt live spp=N: W s (C cpu s), rmse E
#   irrcache a=A M=M: bake W s (C cpu s), live 16 spp W s (C cpu s), rmse E
#   equal time a=A M=M spp=S: bake+live C cpu s (budget B); rmse E; pt live rmse E' at C cpu s; ratio E'/E
# Images: OUT/*.exr and the .png previews beside them. Exit 0, 1 a run failed, 2 usage.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
size=128x128
out="$root/out/bench-gi-live"
ref_spp=4096
bin="${NYTR_BIN:-$root/build/bin}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --size) size="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --reference-spp) ref_spp="${2:?}"; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "gi_live_cornell.sh: unknown argument $1" >&2; exit 2 ;;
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
fit() { awk -v a="$1" -v b="$2" 'BEGIN { c1 = (b - a) / 48; c0 = a - 16 * c1; if (c0 < 0) c0 = 0; printf "%.6f %.6f", c0, c1 }'; }
add() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a + b }'; }
timed() {  # timed LOG CMD...: sets wall and cpu of CMD's process
  local log="$1"; shift
  local TIMEFORMAT='%R %U %S' t
  t="$( { time "$@" > "$log" 2>&1; } 2>&1 )" || { echo "gi_live_cornell.sh: failed: $* (see $log)" >&2; exit 1; }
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
  echo "reference: nytr-render pt $ref_spp spp, $wall s (made now)"
else
  echo "reference: $ref (kept)"
fi

# ---- pt live: the curve ----
pt_t=(); pt_e=()
for spp in 16 64 256 1024; do
  timed "$out/pt-live-$spp.log" "$bin/nytr-effect" "${common[@]}" "${pt[@]}" --live --set "film.spp=$spp" \
    -o "$out/pt-live-$spp.exr"
  e="$(rmse "$out/pt-live-$spp.exr" "$ref")"
  pt_t+=("$cpu"); pt_e+=("$e")
  [[ $spp == 256 ]] && { budget=$cpu; pt256_e=$e; }
  echo "pt live spp=$spp: $wall s ($cpu cpu s), rmse $e"
done
pt_at() {  # PT's RMSE at a CPU time, on the log-log curve (extrapolated as 1/sqrt(t))
  awk -v T="$1" -v ts="${pt_t[*]}" -v es="${pt_e[*]}" 'BEGIN {
    n = split(ts, t, " "); split(es, e, " ");
    if (T <= t[1]) { print e[1] * sqrt(t[1] / T); exit }
    for (i = 1; i < n; ++i) if (T <= t[i+1]) {
      f = (log(T) - log(t[i])) / (log(t[i+1]) - log(t[i]));
      print exp(log(e[i]) + f * (log(e[i+1]) - log(e[i]))); exit }
    print e[n] * sqrt(t[n] / T) }'
}

# ---- irrcache live: bake, then live at 16 and 64 spp, then at the spp that fills the budget ----
run_cache() {
  local label="$1" a="$2" m="$3"
  local cache="$out/irrcache-$label.nyi"
  timed "$out/bake-$label.log" "$bin/nytr-irradiance" "${common[@]}" --accuracy "$a" --theta-samples "$m" -o "$cache"
  local bw=$wall bc=$cpu
  local ic=(--set integrator.type=irrcache
            --set "integrator.indirect={\"type\":\"irradiance_cache\",\"file\":\"$cache\",\"accuracy\":$a}")
  timed "$out/live-$label-16.log" "$bin/nytr-effect" "${common[@]}" "${ic[@]}" --live --set film.spp=16 \
    -o "$out/irrcache-live-$label-16.exr"
  local c16=$cpu
  echo "irrcache $label: bake $bw s ($bc cpu s), live 16 spp $wall s ($cpu cpu s)," \
       "rmse $(rmse "$out/irrcache-live-$label-16.exr" "$ref")"
  timed "$out/live-$label-64.log" "$bin/nytr-effect" "${common[@]}" "${ic[@]}" --live --set film.spp=64 \
    -o "$out/irrcache-live-$label-64.exr"
  local c0 c1 spp
  read -r c0 c1 <<< "$(fit "$c16" "$cpu")"
  spp="$(awk -v B="$budget" -v b="$bc" -v c0="$c0" -v c1="$c1" 'BEGIN { s = int((B - b - c0) / c1); p = 0
    if (s >= 1) { p = 1; while (2 * p <= s) p *= 2 } print p }')"
  if [[ $spp == 0 ]]; then
    echo "equal time $label: the bake alone ($bc cpu s) exceeds the budget ($budget cpu s)"
    return
  fi
  timed "$out/live-$label-eq.log" "$bin/nytr-effect" "${common[@]}" "${ic[@]}" --live --set "film.spp=$spp" \
    -o "$out/irrcache-live-$label-eq.exr"
  local tot e pe
  tot="$(add "$bc" "$cpu")"
  e="$(rmse "$out/irrcache-live-$label-eq.exr" "$ref")"
  pe="$(pt_at "$tot")"
  echo "equal time $label spp=$spp: bake+live $tot cpu s (budget $budget: pt live 256 spp, rmse $pt256_e);" \
       "rmse $e; pt live rmse $pe at $tot cpu s; ratio $(awk -v p="$pe" -v i="$e" 'BEGIN { printf "%.2f", p / i }')"
}
run_cache a0.5-M10 0.5 10
run_cache a0.25-M16 0.25 16

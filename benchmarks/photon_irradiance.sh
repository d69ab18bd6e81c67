#!/usr/bin/env bash
# photon_map's final gathering with and without precomputed irradiance at the photons (Christensen
# 1999), on the diffuse Cornell box of pipelines/scenes/cornell-gi, as whole nytr-render processes.
#
#   benchmarks/photon_irradiance.sh [--size WxH] [--reference-spp N] [--spp N] [--gather N]
#                                   [--photons N] [--threads N] [--out DIR]
#
# 1. A reference: nytr pt at --reference-spp (default 4096, seed 7; kept in --out and reused).
# 2. One photon file, nytr-photons --photons N (default 200000) --caustic-photons 0, shared by both
#    photon_map runs, so they differ only in how a gather hit is answered.
# 3. photon_map at --spp (default 16) with --gather final-gather rays (default 16): the k-nearest
#    density estimate at each gather hit (off), then "precomputed_irradiance": true (on), then on
#    again at the largest power-of-two spp whose CPU time stays within the off run's (equal time).
# 4. pt at 256 spp, its RMSE scaled to each photon_map run's CPU seconds by MSE ∝ 1 / time (pt is
#    unbiased): rmse(pt) / rmse(photon_map) at equal time (above 1: photon_map wins).
# Times: wall and CPU seconds (user + system) of each whole process, loading, reading the photons
# and the precomputation included (bash's `time`; the machine is shared, so compare the ratios of
# one run). RMSE over R, G, B against the reference (oiiotool --diff). Previews beside the EXRs.
# Exit: 0 ok, 1 a run failed, 2 usage error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
size=128x128
out="$root/out/bench-photon-irradiance"
ref_spp=4096
spp=16
gather=16
photons=200000
threads="$(nproc)"
bin="${NYTR_BIN:-$root/build/bin}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --size) size="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --reference-spp) ref_spp="${2:?}"; shift 2 ;;
    --spp) spp="${2:?}"; shift 2 ;;
    --gather) gather="${2:?}"; shift 2 ;;
    --photons) photons="${2:?}"; shift 2 ;;
    --threads) threads="${2:?}"; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "photon_irradiance.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
command -v oiiotool >/dev/null || { echo "photon_irradiance.sh: oiiotool (Debian: openimageio-tools) is needed" >&2; exit 1; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
scene="$root/pipelines/scenes/cornell-gi/cornell-gi.json"
nyg="$out/cornell-box.nyg"
"$bin/nytr-mesh" -q "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$nyg"
common=("$scene" --set "objects.0.geometry=\"$nyg\"" --size "$size" --threads "$threads")

timed() {  # timed LOG CMD...: sets wall and cpu
  local log="$1"; shift
  local TIMEFORMAT='%R %U %S' t
  t="$( { time "$@" > "$log" 2>&1; } 2>&1 )" || { echo "photon_irradiance.sh: failed: $* (see $log)" >&2; exit 1; }
  read -r wall u s <<< "$t"
  cpu="$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.3f", u + s }')"
}
rmse() {
  { oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --diff 2>&1 || true; } \
    | awk '/RMS error/ { e = $NF } /^PASS/ && e == "" { e = 0 } END { print (e == "" ? "n/a" : e) }'
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }

ref="$out/reference-$size-$ref_spp.exr"
if [[ ! -f "$ref" ]]; then
  timed "$out/reference.log" "$bin/nytr-render" "${common[@]}" --set 'integrator={"type":"pt"}' --spp "$ref_spp" \
    --seed 7 -o "$ref"
  echo "reference: nytr pt $ref_spp spp, wall $wall s (made now)"
else
  echo "reference: $ref (kept)"
fi

timed "$out/photons.log" "$bin/nytr-photons" "$scene" --set "objects.0.geometry=\"$nyg\"" --photons "$photons" \
  --caustic-photons 0 --threads "$threads" -o "$out/cornell.nyp"
echo "photons: $photons global, wall $wall s, cpu $cpu s"

pm() {  # pm NAME SPP PRECOMPUTED
  timed "$out/$1.log" "$bin/nytr-render" "${common[@]}" --spp "$2" \
    --set "integrator={\"type\":\"photon_map\",\"photons\":\"$out/cornell.nyp\",\"gather_rays\":$gather,\"precomputed_irradiance\":$3}" \
    -o "$out/$1.exr"
  e="$(rmse "$out/$1.exr" "$ref")"
  echo "photon_map $2 spp x $gather gather rays, precomputed_irradiance $3: wall $wall s, cpu $cpu s, rmse $e"
}
pm off "$spp" false
off_wall=$wall off_cpu=$cpu off_e=$e
pm on "$spp" true
on_wall=$wall on_cpu=$cpu on_e=$e
echo "ratios (off / on): wall $(ratio "$off_wall" "$on_wall"), cpu $(ratio "$off_cpu" "$on_cpu"), rmse on / off $(ratio "$on_e" "$off_e")"
# Equal time: the largest power of two spp whose CPU time, extrapolated linearly from the on run, fits the off run's.
eq=$(awk -v s="$spp" -v a="$on_cpu" -v b="$off_cpu" 'BEGIN { n = s; while (2 * n * a / s <= b) n *= 2; print n }')
if [[ "$eq" -gt "$spp" ]]; then
  pm "on-$eq" "$eq" true
  echo "equal time: rmse off / on-$eq $(ratio "$off_e" "$e") (cpu $off_cpu s against $cpu s)"
fi

# ---- pt at equal time
timed "$out/pt-256.log" "$bin/nytr-render" "${common[@]}" --set 'integrator={"type":"pt"}' --spp 256 -o "$out/pt-256.exr"
pt_cpu=$cpu pt_e="$(rmse "$out/pt-256.exr" "$ref")"
echo "pt 256 spp: wall $wall s, cpu $pt_cpu s, rmse $pt_e"
at() { awk -v e="$pt_e" -v t="$pt_cpu" -v c="$1" 'BEGIN { printf "%.4g", e * sqrt(t / c) }'; }
echo "pt at off's cpu: rmse $(at "$off_cpu"), pt / off $(ratio "$(at "$off_cpu")" "$off_e")"
echo "pt at on's cpu: rmse $(at "$on_cpu"), pt / on $(ratio "$(at "$on_cpu")" "$on_e")"

#!/usr/bin/env bash
# Integrators with preparation passes on a loopback cluster against the same render on this machine
# alone (issue 14, item 3: --cluster must never make a render slower than local).
#
#   benchmarks/cluster_gi.sh [--size N] [--rounds R] [--threads N] [--node-threads N]
#                            [--integrators "sppm photon_map irrcache pt"] [--out DIR]
#                            [--baseline BIN_DIR] [--node-speed F] [--pin]
#
# The caustic scene pipelines/scenes/cornell-glass at --size x --size (default 128). Each
# integrator renders with `nytr-render --threads N` (default 2) on this machine, then the same
# command with `--cluster` added, against two polatsk-node processes on loopback (--node-threads
# each, default 1) that the script starts and stops; local and cluster runs alternate, --rounds
# times (default 3). Settings: sppm 16 passes of 50000 photon paths; photon_map 100000 global and
# 50000 caustic photons shot in its preparation pass, 4 spp, 8 final-gather rays, precomputed
# irradiance; irrcache a = 0.5, 16 theta strata, 16 spp; pt 128 spp.
# Every figure is a whole process: wall seconds, and CPU seconds (user + system) of nytr-render and,
# for cluster runs, of the two nodes too (from /proc/PID/stat before and after). Each cluster image
# is checked bit for bit against the local one (nytr-idiff --fail 0).
# --node-speed F (0.01-1, default 1) runs every node's tasks at that fraction of full speed
# (polatsk-node --speed): slow PCs, against which the tool's own threads must keep the render from
# becoming slower than local.
# --pin runs nytr-render (local and cluster alike) on core 0 and the nodes on the other cores
# (taskset), so the nodes take no CPU from the tool's process, as on separate machines; use it with
# --threads 1 on a 2-core machine.
# With --baseline, another build's binaries (nytr-render and polatsk-node of an earlier commit) run
# the same renders beside this build's, with two nodes of their own, alternating with them: a
# before/after comparison made at the same time on the same machine.
# From each cluster run's -v log: the batches, the seconds spent in them, bytes to and from the
# nodes, the share of results this process computed itself, speculative copies.
# Output: one line per run, then per integrator the median walls and the ratio cluster / local
# (above 1: the cluster is slower).
# Exit: 0 ok, 1 a render failed or a cluster image differs, 2 usage error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
size=128
rounds=3
threads=2
node_threads=1
integrators="sppm photon_map irrcache pt"
out="$root/out/cluster-gi"
bin="${NYTR_BIN:-$root/build/bin}"
baseline=""
node_speed=1
pin_tool=()
pin_nodes=()

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
die_usage() { echo "cluster_gi.sh: $*" >&2; usage >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --size) size="${2:?}"; shift 2 ;;
    --rounds) rounds="${2:?}"; shift 2 ;;
    --threads) threads="${2:?}"; shift 2 ;;
    --node-threads) node_threads="${2:?}"; shift 2 ;;
    --integrators) integrators="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --baseline) baseline="${2:?}"; shift 2 ;;
    --node-speed) node_speed="${2:?}"; shift 2 ;;
    --pin)
      [[ "$(nproc)" -ge 2 ]] || die_usage "--pin needs at least 2 cores"
      pin_tool=(taskset -c 0)
      pin_nodes=(taskset -c "1-$(($(nproc) - 1))")
      shift
      ;;
    -h | --help) usage; exit 0 ;;
    *) die_usage "unknown argument $1" ;;
  esac
done
for b in nytr-render nytr-mesh nytr-idiff polatsk-node; do
  [[ -x "$bin/$b" ]] || { echo "cluster_gi.sh: build $bin/$b first" >&2; exit 1; }
done
mkdir -p "$out"

settings() {  # settings INTEGRATOR: the --set arguments
  case "$1" in
    sppm) echo 'integrator={"type": "sppm", "passes": 16, "photons_per_pass": 50000}' ;;
    photon_map) echo 'integrator={"type": "photon_map", "global_photons": 100000, "caustic_photons": 50000,
      "gather_rays": 8, "precomputed_irradiance": true}' ;;
    irrcache) echo 'integrator={"type": "irrcache", "indirect": {"type": "irradiance_cache", "accuracy": 0.5,
      "theta_samples": 16}}' ;;
    pt) echo 'integrator={"type": "pt"}' ;;
    *) die_usage "unknown integrator $1" ;;
  esac
}
spp() { case "$1" in sppm) echo 1 ;; pt) echo 128 ;; irrcache) echo 16 ;; *) echo 4 ;; esac; }

"$bin/nytr-mesh" "$root/pipelines/scenes/cornell-glass/cornell-glass.obj" -o "$out/cornell-glass.nyg" -q
cp "$root/pipelines/scenes/cornell-glass/scene.json" "$out/glass.json"

base=$((26000 + ($$ % 1000) * 4))
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
}
trap cleanup EXIT
declare -A node_pids  # build -> the pids of its two nodes
start_nodes() {       # start_nodes BUILD BIN PORT: two nodes on PORT and PORT + 1
  local build="$1" nb="$2" pa="$3" n=0
  "${pin_nodes[@]}" "$nb/polatsk-node" --listen "127.0.0.1:$pa" --threads "$node_threads" --speed "$node_speed" -q \
    > "$out/node-$build-a.log" 2>&1 &
  pids+=($!)
  node_pids[$build]="$!"
  sleep 0.3
  "${pin_nodes[@]}" "$nb/polatsk-node" --listen "127.0.0.1:$((pa + 1))" --join "127.0.0.1:$pa" --threads "$node_threads" \
    --speed "$node_speed" -q > "$out/node-$build-b.log" 2>&1 &
  pids+=($!)
  node_pids[$build]+=" $!"
  for _ in $(seq 1 50); do
    n="$(timeout 10 "$nb/polatsk-node" --status "127.0.0.1:$pa" 2> /dev/null | tail -n +2 | wc -l)"
    [[ "$n" -ge 2 ]] && return 0
    sleep 0.2
  done
  echo "cluster_gi.sh: the nodes of $build do not see each other" >&2
  exit 1
}
declare -A bins ports
builds="new"
bins[new]="$bin"
ports[new]=$((base + 1))
start_nodes new "$bin" "${ports[new]}"
if [[ -n "$baseline" ]]; then
  builds="baseline new"
  bins[baseline]="$baseline"
  ports[baseline]=$((base + 3))
  start_nodes baseline "$baseline" "${ports[baseline]}"
fi

tck="$(getconf CLK_TCK)"
node_cpu() {  # node_cpu BUILD: CPU seconds of its nodes so far
  local s=0 p
  for p in ${node_pids[$1]}; do s=$((s + $(awk '{print $14 + $15}' "/proc/$p/stat"))); done
  echo "scale=3; $s / $tck" | bc
}

# run NAME INTEGRATOR BIN [--cluster ADDR]: prints "wall cpu".
run() {
  local name="$1" integ="$2" rb="$3"
  shift 3
  local log="$out/$name.log"
  /usr/bin/time -f "%e %U %S" -o "$out/$name.time" "${pin_tool[@]}" "$rb/nytr-render" "$out/glass.json" --size "${size}x$size" \
    --spp "$(spp "$integ")" --set "$(settings "$integ")" --threads "$threads" --no-preview -o "$out/$name.exr" -v \
    "$@" 2> "$log" || { echo "cluster_gi.sh: $name failed (see $log)" >&2; exit 1; }
  awk '{printf "%s %.2f\n", $1, $2 + $3}' "$out/$name.time"
}

# log_summary LOG: batches, seconds in them, MB from and to the nodes, share of results run here,
# speculative copies.
log_summary() {
  awk '
    /polatsk: batch of/ {
      nb++; for (i = 1; i <= NF; i++) {
        if ($i == "in" && $(i + 1) ~ /^[0-9.]+$/ && $(i + 2) == "s;") secs += $(i + 1)
        if ($i == "B" && $(i + 1) == "out,") bout += $(i - 1)
        if ($i == "B" && $(i + 1) == "in") bin += $(i - 1)
        if ($i == "speculative") spec += $(i + 1)
      }
    }
    /polatsk:   / {
      for (i = 1; i <= NF; i++) if ($i == "results,") { r = $(i - 1); total += r; if ($0 ~ /polatsk:   local:/) here += r }
    }
    END {
      printf "%d batches, %.2f s in batches, %.1f MB in / %.1f MB out, %.0f%% of results here, %d speculative",
             nb, secs, bin / 1e6, bout / 1e6, (total > 0 ? 100 * here / total : 0), spec
    }' "$1"
}

declare -A walls
fail=0
echo "# cornell-glass ${size}x$size, nytr-render --threads $threads; cluster: 2 nodes x $node_threads thread(s) at speed $node_speed + this process${pin_tool[*]:+; pinned: nytr-render on core 0, nodes on the others}"
echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
  for integ in $integrators; do
    for build in $builds; do
      rb="${bins[$build]}"
      tag="$integ-$build"
      [[ -n "$baseline" ]] || tag="$integ"
      read -r w c <<< "$(run "$tag-local-$r" "$integ" "$rb")"
      walls[$tag.local]+="$w "
      printf "%-20s round %d  local    wall %6.2f s  cpu %6.2f s\n" "$tag" "$r" "$w" "$c"
      n0="$(node_cpu "$build")"
      read -r w c <<< "$(run "$tag-cluster-$r" "$integ" "$rb" --cluster "127.0.0.1:${ports[$build]}")"
      nc="$(echo "$(node_cpu "$build") - $n0" | bc)"
      walls[$tag.cluster]+="$w "
      same="same bits"
      if ! "$bin/nytr-idiff" "$out/$tag-cluster-$r.exr" "$out/$tag-local-$r.exr" --fail 0 > "$out/idiff.log" 2>&1; then
        same="DIFFERS from local"
        fail=1
      fi
      grep -q "rendering on this machine only" "$out/$tag-cluster-$r.log" && same="$same, FELL BACK to local"
      printf "%-20s round %d  cluster  wall %6.2f s  cpu %6.2f s + nodes %5.2f s  %s; %s\n" "$tag" "$r" "$w" "$c" \
        "$nc" "$same" "$(log_summary "$out/$tag-cluster-$r.log")"
    done
  done
done
median() { tr ' ' '\n' | grep . | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
echo "# medians over $rounds rounds (wall seconds)"
for integ in $integrators; do
  for build in $builds; do
    tag="$integ-$build"
    [[ -n "$baseline" ]] || tag="$integ"
    l="$(median <<< "${walls[$tag.local]}")"
    c="$(median <<< "${walls[$tag.cluster]}")"
    printf "%-20s local %6.2f s  cluster %6.2f s  cluster/local %s\n" "$tag" "$l" "$c" "$(echo "scale=2; $c / $l" | bc)"
  done
done
echo "# machine at the end: load $(cut -d' ' -f1-3 /proc/loadavg)"
exit "$fail"

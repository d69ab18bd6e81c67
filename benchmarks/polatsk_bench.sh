#!/usr/bin/env bash
# polatsk cluster benchmarks, all on loopback, each figure a ratio against a baseline run in this
# script (benchmarks/README.md, "polatsk"):
#   1. the seed's experiment: mean time of a remote sin() call, single-call latency and pipelined
#      throughput, polatsk vs a plain ZeroMQ REQ/REP loop vs gRPC unary calls (sync and async), with
#      two floors: a DEALER/ROUTER ping-pong on polatsk's sockets and a bare TCP socket pair;
#   2. bytes on the wire per fine task;
#   3. tile-render scaling of nytr-render --cluster with 1, 2 and 4 node processes, and with one of
#      two nodes slowed to a quarter of its speed.
# Usage: benchmarks/polatsk_bench.sh [BIN_DIR]   (default build/bin). CALLS=N to change the sample;
# SIZE=WxH and SPP=N the scaling render (320x240, 128 spp: about 6 s locally), RENDER_ROUNDS=N its rounds;
# COMPARE_BIN=DIR adds another build's polatsk-node and polatsk-batch (e.g. before a change) to the
# rounds of part 1; SKIP_RENDER=1 stops after part 2, SKIP_RPC=1 runs part 3 only.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/bin}"
calls="${CALLS:-5000}"
pipelined="${PIPELINED:-200000}"
cmp="${COMPARE_BIN:-}"
out="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$out"
}
trap cleanup EXIT
base=$((24000 + ($$ % 500) * 10))
# Always run in a subshell (& or $(...)): it replaces that subshell, so $! is the program itself.
pin() { if command -v taskset > /dev/null && [[ $(nproc) -gt 1 ]]; then exec taskset -c "$1" "${@:2}"; else exec "${@:2}"; fi; }
field() { awk -v k="$1" '{for (i = 1; i < NF; ++i) if ($i == k) print $(i + 1)}' <<< "$2"; }
ratio() { echo "scale=2; $1 / $2" | bc; }
now() { date +%s.%N; }
median() { tr ' ' '\n' <<< "$*" | sed '/^$/d' | sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }

if [[ -z "${SKIP_RPC:-}" ]]; then  # parts 1 and 2
echo "== 1. remote sin(): $calls single calls, $pipelined pipelined (servers pinned to core 1, clients to core 0)"
echo "(load at the start: $(cut -d' ' -f1-3 /proc/loadavg))"
[[ -n "$cmp" ]] && echo "(COMPARE_BIN: $cmp)"
pin 1 "$bin/polatsk-node" --listen "127.0.0.1:$base" --threads 1 -q &
pids+=($!)
pin 1 "$bin/polatsk_rpc_bench" zmq-server $((base + 1)) &
pids+=($!)
pin 1 "$bin/polatsk_rpc_bench" grpc-server $((base + 2)) &
pids+=($!)
pin 1 "$bin/polatsk_rpc_bench" router-server $((base + 3)) &
pids+=($!)
pin 1 "$bin/polatsk_rpc_bench" tcp-server $((base + 4)) &
pids+=($!)
if [[ -n "$cmp" ]]; then
  pin 1 "$cmp/polatsk-node" --listen "127.0.0.1:$((base + 5))" --threads 1 -q &
  pids+=($!)
fi
sleep 1
rounds="${ROUNDS:-3}"
PL="" PT="" CL="" CT="" ZL="" DL="" TL="" GL="" GT=""
batch() {  # batch BIN_DIR PORT TASKS BATCHES [-v]: one polatsk-batch run of remote sin() calls
  pin 0 "$1/polatsk-batch" --kind sin --tasks "$3" --batches "$4" --no-local --cluster "127.0.0.1:$2" "${@:5}"
}
for round in $(seq 1 "$rounds"); do  # alternating rounds; the machine is shared, medians are printed
  p_lat="$(batch "$bin" "$base" 1 "$calls")"
  # The compared build right after this one's, latency then throughput, so a load change hits both.
  [[ -n "$cmp" ]] && c_lat="$(batch "$cmp" $((base + 5)) 1 "$calls")"
  z_lat="$(pin 0 "$bin/polatsk_rpc_bench" zmq-client $((base + 1)) "$calls")"
  d_lat="$(pin 0 "$bin/polatsk_rpc_bench" dealer-client $((base + 3)) "$calls")"
  t_lat="$(pin 0 "$bin/polatsk_rpc_bench" tcp-client $((base + 4)) "$calls")"
  g_lat="$(pin 0 "$bin/polatsk_rpc_bench" grpc-client $((base + 2)) "$calls" 1)"
  p_thr="$(batch "$bin" "$base" "$pipelined" 1 -v 2> "$out/bytes.log")"
  [[ -n "$cmp" ]] && c_thr="$(batch "$cmp" $((base + 5)) "$pipelined" 1)"
  g_thr="$(pin 0 "$bin/polatsk_rpc_bench" grpc-client $((base + 2)) "$((pipelined / 4))" 256)"
  PL+=" $(field per_task_us "$p_lat")" PT+=" $(field tasks_per_s "$p_thr")" ZL+=" $(field per_call_us "$z_lat")"
  DL+=" $(field per_call_us "$d_lat")" TL+=" $(field per_call_us "$t_lat")"
  GL+=" $(field per_call_us "$g_lat")" GT+=" $(field calls_per_s "$g_thr")"
  line="round $round: polatsk $(field per_task_us "$p_lat") us, $(field tasks_per_s "$p_thr")/s;"
  if [[ -n "$cmp" ]]; then
    CL+=" $(field per_task_us "$c_lat")" CT+=" $(field tasks_per_s "$c_thr")"
    line+=" compared build $(field per_task_us "$c_lat") us, $(field tasks_per_s "$c_thr")/s;"
  fi
  line+=" REQ/REP $(field per_call_us "$z_lat") us; DEALER/ROUTER $(field per_call_us "$d_lat") us;"
  echo "$line TCP $(field per_call_us "$t_lat") us; gRPC $(field per_call_us "$g_lat") us, $(field calls_per_s "$g_thr")/s"
done
pl=$(median $PL) pt=$(median $PT) zl=$(median $ZL) dl=$(median $DL) tl=$(median $TL) gl=$(median $GL) gt=$(median $GT)
echo "medians of $rounds rounds:"
printf "%-40s %12s %14s\n" "" "latency (us)" "pipelined (/s)"
printf "%-40s %12.1f %14.0f\n" "polatsk (batch of 1 / of $pipelined)" "$pl" "$pt"
if [[ -n "$cmp" ]]; then
  cl=$(median $CL) ct=$(median $CT)
  printf "%-40s %12.1f %14.0f\n" "polatsk, COMPARE_BIN build" "$cl" "$ct"
fi
printf "%-40s %12.1f %14s\n" "ZeroMQ REQ/REP loop" "$zl" "-"
printf "%-40s %12.1f %14s\n" "ZeroMQ DEALER/ROUTER, zmq_poll (floor)" "$dl" "-"
printf "%-40s %12.1f %14s\n" "TCP socket pair, no library (floor)" "$tl" "-"
printf "%-40s %12.1f %14.0f\n" "gRPC unary (sync / async, 256)" "$gl" "$gt"
echo "polatsk vs gRPC: latency $(ratio "$gl" "$pl")x faster, pipelined $(ratio "$pt" "$gt")x the throughput (goal 1.38x)"
echo "polatsk vs ZeroMQ REQ/REP: latency $(ratio "$zl" "$pl")x, pipelined $(ratio "$pt" "$(echo "1000000 / $zl" | bc -l)")x"
echo "polatsk vs the DEALER/ROUTER floor: latency $(ratio "$dl" "$pl")x; that floor vs gRPC: $(ratio "$gl" "$dl")x"
[[ -n "$cmp" ]] && echo "polatsk vs the compared build: latency $(ratio "$cl" "$pl")x faster, pipelined $(ratio "$pt" "$ct")x"

echo "== 2. bytes on the wire per fine task (ZeroMQ message bytes, TCP/IP headers not counted)"
bo=$(grep -o "[0-9]* B out" "$out/bytes.log" | tail -1 | awk '{print $1}')
bi=$(grep -o "[0-9]* B in" "$out/bytes.log" | tail -1 | awk '{print $1}')
echo "client -> node: $(ratio "$bo" "$pipelined") B per task (32 B header + 11 B name + 16 B argument record)"
echo "node -> client: $(ratio "$bi" "$pipelined") B per task (32 B header + 8 B result)"
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
wait 2>/dev/null || true
pids=()
fi  # SKIP_RPC
if [[ -n "${SKIP_RENDER:-}" ]]; then
  echo "(machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
  exit 0
fi

echo "== 3. tile-render scaling: nytr-render --cluster, client --threads 1, nodes --threads 1"
echo "(load at the start: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores shared by the client and every node)"
"$bin/nytr-mesh" "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$out/cornell.nyg" -q
# Long enough (about 6 s locally on one thread) that connecting to the cluster and loading the scene
# are a small share of the makespan: 300 tiles of about 20 ms.
cam=(--camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 --fov 39.3077 --size "${SIZE:-320x240}"
  --spp "${SPP:-128}" --tile-size 16 --threads 1 --no-preview)
render() {  # render LABEL [cluster address]: prints the wall time of the whole tool process
  local t0 t1
  t0=$(now)
  if [[ -n "${2:-}" ]]; then  # -v: the batch's log says how many tiles each process rendered
    "$bin/nytr-render" "$out/cornell.nyg" "${cam[@]}" -o "$out/$1.exr" --cluster "$2" -v 2> "$out/$1.log"
  else
    "$bin/nytr-render" "$out/cornell.nyg" "${cam[@]}" -o "$out/$1.exr" -q
  fi
  t1=$(now)
  echo "$t1 - $t0" | bc
}
start_nodes() {  # start_nodes N [speed of the last]
  local n="$1" last="${2:-1}"
  for i in $(seq 1 "$n"); do
    local speed=1 join=()
    [[ $i -eq $n ]] && speed="$last"
    [[ $i -gt 1 ]] && join=(--join "127.0.0.1:$((base + 10))")
    pin $(((i) % $(nproc))) "$bin/polatsk-node" --listen "127.0.0.1:$((base + 9 + i))" --threads 1 --speed "$speed" \
      "${join[@]}" -q &
    pids+=($!)
  done
  sleep 1.5
}
stop_nodes() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  pids=()
  sleep 0.5
}
check() {  # check LABEL: the cluster image must equal the local one
  "$bin/nytr-idiff" "$out/$1.exr" "$out/local.exr" --fail 0 > /dev/null || echo "WARNING: the $1 render differs"
}
# Alternating rounds (RENDER_ROUNDS, default 1), medians printed: a load change hits every case.
TL="" T1="" T2="" T4="" TS="" S1="" S2="" S4="" SS=""
for round in $(seq 1 "${RENDER_ROUNDS:-1}"); do
  tl=$(render local)
  TL+=" $tl"
  line="round $round: local $(printf %.2f "$tl") s"
  for n in 1 2 4; do
    start_nodes "$n"
    t=$(render "n$n" "127.0.0.1:$((base + 10))")
    check "n$n"
    stop_nodes
    eval "T$n+=\" $t\" S$n+=\" $(ratio "$tl" "$t")\""
    line+=", $n node(s) $(printf %.2f "$t") s"
  done
  start_nodes 2 0.25
  ts=$(render slow "127.0.0.1:$((base + 10))")
  check slow
  stop_nodes
  TS+=" $ts" SS+=" $(ratio "$ts" "$(echo "$T2" | awk '{print $NF}')")"
  # Tiles delivered by the slowed node (the last one started), against its share of the capacity.
  slow_tiles=$(grep -Eo "127.0.0.1:$((base + 11)): [0-9]+ results" "$out/slow.log" | tail -1 | awk '{print $2}')
  all_tiles=$(grep -Eo "batch of [0-9]+ tasks" "$out/slow.log" | tail -1 | awk '{print $3}')
  echo "$line, 2 nodes one at 1/4 speed $(printf %.2f "$ts") s (the slow node rendered ${slow_tiles:-?} of" \
    "${all_tiles:-?} tiles; its share of the capacity: 0.25 / 2.25 = 11 %)"
done
t_local=$(median $TL) t_two=$(median $T2) t_slow=$(median $TS)
# Ratios are taken within a round (the load of the shared machine drifts between rounds), then their
# median printed beside the median times.
echo "medians of ${RENDER_ROUNDS:-1} round(s) (times; ratios within each round):"
printf "%-38s %8.2f s\n" "local, 1 thread (baseline)" "$t_local"
for n in 1 2 4; do
  eval "t=\$(median \$T$n) r=\$(median \$S$n)"
  printf "%-38s %8.2f s  speed-up %sx\n" "cluster, $n node process(es) + client" "$t" "$r"
done
printf "%-38s %8.2f s  (%sx the full-speed makespan of 2 nodes + client)\n" "2 nodes + client, one at 1/4 speed" \
  "$t_slow" "$(median $SS)"
# Capacity 3 -> 2.25 workers: a slow node that only takes its own share stretches the makespan by at
# most 3 / 2.25 = 1.33x.
echo "bound if the slow node only costs its own share: 1.33x"
echo "(machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"

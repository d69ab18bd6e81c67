#!/usr/bin/env bash
# The cluster backend with several polatsk-node processes on loopback (polatsk/README.md, "Faults"):
# membership from one address, kill -9 and SIGSTOP of a node mid-batch, a node joining mid-batch,
# garbage bytes to a port, members that send garbage / an old protocol version / a result for a task
# they were not given / false failures, CURVE keys (a wrong key is refused), and a real render.
# Every result must be bit-identical to the local run; every step is bounded by `timeout`.
# Usage: cluster_test.sh SOURCE_DIR BIN_DIR
set -euo pipefail
root="$1" bin="$2"
# shellcheck source=lib.sh
source "$root/tests/cluster/lib.sh"

# Each cluster script has ports of its own (cluster 20000-21999, blob cache 22000-22999, prepare
# 23000-24999, slurm 25000-31999), all below the ephemeral ports (32768-60999) from which every
# outgoing connection and the unit tests' free_port() draw.
base=$((20000 + ($$ % 200) * 10))
port() { echo $((base + $1)); }
node() {  # node NAME PORT [extra args...]: starts a polatsk-node in the background
  local name="$1" p="$2"
  shift 2
  "$bin/polatsk-node" --listen "127.0.0.1:$p" --threads 1 "$@" > "$out/$name.log" 2>&1 &
  pids+=($!)
  eval "pid_$name=$!"
}
members() { timeout 10 "$bin/polatsk-node" --status "127.0.0.1:$1" "${@:2}" 2>/dev/null | tail -n +2 | wc -l; }
wait_members() {  # wait_members PORT COUNT [keys args]
  for _ in $(seq 1 50); do
    [[ "$(members "$1" "${@:3}")" -ge "$2" ]] && return 0
    sleep 0.2
  done
  fail "the node on port $1 does not see $2 members"
}
wait_member() {  # wait_member PORT MEMBER_PORT: the node on PORT lists 127.0.0.1:MEMBER_PORT
  for _ in $(seq 1 50); do
    timeout 10 "$bin/polatsk-node" --status "127.0.0.1:$1" 2>/dev/null | grep -q "127.0.0.1:$2 " && return 0
    sleep 0.2
  done
  fail "the node on port $1 does not list 127.0.0.1:$2"
}
batch() { timeout 120 "$bin/polatsk-batch" "$@"; }
digest() { awk '{print $2}' <<< "$1"; }

# Reference: the same batches on this machine alone.
spin=(--kind spin --tasks 60 --micros 20000 --bytes 256)
ref_spin="$(digest "$(batch "${spin[@]}" --threads 1)")"
ref_sin="$(digest "$(batch --kind sin --tasks 20000 --rounds 10 --threads 1)")"
[[ "$ref_spin" =~ ^[0-9a-f]{16}$ ]] || fail "no local digest"

# 1. Membership spreads from one address: B and C know only A.
node a "$(port 1)"
sleep 0.3
node b "$(port 2)" --join "127.0.0.1:$(port 1)"
node c "$(port 3)" --join "127.0.0.1:$(port 1)"
wait_members "$(port 1)" 3
wait_members "$(port 2)" 3
echo "ok: membership spreads from one address"

# 2. A plain cluster run: identical, the nodes did work, the placement policy is in the -v log.
r="$(batch "${spin[@]}" --threads 1 --cluster "127.0.0.1:$(port 1)" -v 2> "$out/client2.log")"
[[ "$(digest "$r")" == "$ref_spin" ]] || fail "cluster digest differs: $r"
grep -q "coarse: earliest predicted completion" "$out/client2.log" || fail "no coarse placement in the -v log"
grep -Eq "tcp://127.0.0.1:$(port 2): [1-9][0-9]* results" "$out/client2.log" || fail "node b got no work"
r="$(batch --kind sin --tasks 20000 --rounds 10 --threads 1 --cluster "127.0.0.1:$(port 1)" -v 2> "$out/client2s.log")"
[[ "$(digest "$r")" == "$ref_sin" ]] || fail "fine-task cluster digest differs: $r"
grep -q "fine: performance-weighted random node" "$out/client2s.log" || fail "no fine placement in the -v log"
echo "ok: cluster runs are bit-identical (coarse and fine)"

# 3. kill -9 of a node mid-batch.
batch "${spin[@]}" --threads 1 --cluster "127.0.0.1:$(port 1)" -v > "$out/r3" 2> "$out/client3.log" &
bp=$!
sleep 0.6
kill -9 "$pid_b"
wait "$bp" || fail "batch failed after kill -9"
[[ "$(digest "$(cat "$out/r3")")" == "$ref_spin" ]] || fail "digest differs after kill -9"
# Its task is copied by speculation (an overrun) or re-issued when the node is dropped for silence.
grep -Eq "dropping node tcp://127.0.0.1:$(port 2)|speculative copy of task .* on tcp://127.0.0.1:$(port 2)\)" \
  "$out/client3.log" || fail "the killed node's task was not recovered"
echo "ok: kill -9 mid-batch"

# 4. SIGSTOP of a node mid-batch (a stalled PC), resumed after the batch: its late results are dropped.
start=$(date +%s.%N)
batch "${spin[@]}" --threads 1 --cluster "127.0.0.1:$(port 1)" -v > "$out/r4" 2> "$out/client4.log" &
bp=$!
sleep 0.5
kill -STOP "$pid_c"
wait "$bp" || fail "batch failed with a stopped node"
kill -CONT "$pid_c"
[[ "$(digest "$(cat "$out/r4")")" == "$ref_spin" ]] || fail "digest differs with a stopped node"
elapsed=$(echo "$(date +%s.%N) - $start" | bc)
# 60 tasks x 20 ms = 1.2 s of work; bounded: the stall costs at most the drop time, never a hang.
(($(echo "$elapsed < 15" | bc))) || fail "batch with a stopped node took $elapsed s"
echo "ok: SIGSTOP mid-batch ($elapsed s)"

# 5. A node joining mid-batch gets work at once.
long=(--kind spin --tasks 120 --micros 25000 --bytes 64)
ref_long="$(digest "$(batch "${long[@]}" --threads 1)")"
batch "${long[@]}" --threads 1 --cluster "127.0.0.1:$(port 1)" -v > "$out/r5" 2> "$out/client5.log" &
bp=$!
sleep 0.4
node d "$(port 4)" --join "127.0.0.1:$(port 1)"
wait "$bp" || fail "batch failed with a joining node"
[[ "$(digest "$(cat "$out/r5")")" == "$ref_long" ]] || fail "digest differs with a joining node"
grep -Eq "tcp://127.0.0.1:$(port 4): [1-9][0-9]* results" "$out/client5.log" || fail "the joining node got no work"
echo "ok: a node joining mid-batch gets work"

# 6. Garbage bytes to the port during a batch: the node survives, the batch is identical.
batch "${spin[@]}" --threads 1 --cluster "127.0.0.1:$(port 1)" > "$out/r6" 2> "$out/client6.log" &
bp=$!
for _ in 1 2 3; do
  head -c 20000 /dev/urandom > "/dev/tcp/127.0.0.1/$(port 1)" 2>/dev/null || true
  head -c 64 /dev/zero > "/dev/tcp/127.0.0.1/$(port 4)" 2>/dev/null || true
  sleep 0.1
done
wait "$bp" || fail "batch failed with garbage on the port"
[[ "$(digest "$(cat "$out/r6")")" == "$ref_spin" ]] || fail "digest differs with garbage on the port"
wait_members "$(port 1)" 2
echo "ok: garbage bytes to the port"

# 7. Members that speak the protocol wrongly are dropped and logged; results stay identical.
for mode in garbage version unasked fail; do
  "$bin/rogue-node" --listen "127.0.0.1:$(port 5)" --join "127.0.0.1:$(port 1)" --mode "$mode" > "$out/rogue.log" 2>&1 &
  rp=$!
  pids+=($rp)
  wait_member "$(port 1)" "$(port 5)"
  r="$(batch "${spin[@]}" --threads 1 --cluster "127.0.0.1:$(port 1)" -v 2> "$out/client7$mode.log")" ||
    fail "batch failed with a rogue member ($mode)"
  [[ "$(digest "$r")" == "$ref_spin" ]] || fail "digest differs with a rogue member ($mode)"
  grep -q "dropping node tcp://127.0.0.1:$(port 5)" "$out/client7$mode.log" || fail "rogue member ($mode) not dropped"
  case $mode in
    garbage) grep -q "bad magic" "$out/client7$mode.log" || fail "garbage not named in the log" ;;
    version) grep -q "protocol version 0" "$out/client7$mode.log" || fail "old version not named in the log" ;;
    unasked) grep -q "which it was not given" "$out/client7$mode.log" || fail "unasked result not named" ;;
    fail) grep -q "failed there (rogue failure) but not here" "$out/client7$mode.log" || fail "false failure not named" ;;
  esac
  kill "$rp"
  wait "$rp" 2>/dev/null || true
  for _ in $(seq 1 50); do  # its heartbeat stops: the members forget it
    timeout 10 "$bin/polatsk-node" --status "127.0.0.1:$(port 1)" | grep -q "127.0.0.1:$(port 5) " || break
    sleep 0.2
  done
done
echo "ok: rogue members dropped (garbage, old version, unasked result, false failure)"

# 8. A real render: nytr-render --cluster gives the same pixels as the local render.
"$bin/nytr-mesh" "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$out/cornell.nyg" -q
cam=(--camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 --fov 39.3077 --size 96x72 --spp 8)
timeout 120 "$bin/nytr-render" "$out/cornell.nyg" "${cam[@]}" --tile-size 16 --threads 1 -o "$out/local.exr" -q
timeout 120 "$bin/nytr-render" "$out/cornell.nyg" "${cam[@]}" --tile-size 16 --threads 1 -o "$out/cluster.exr" \
  --cluster "127.0.0.1:$(port 1)" -v 2> "$out/render.log" || fail "cluster render failed"
# Which members get tiles depends on their measured speeds and the machine's load: any member will do.
grep -Eq "tcp://127.0.0.1:[0-9]+: [1-9][0-9]* results" "$out/render.log" || fail "no render tile ran on a node"
"$bin/nytr-idiff" "$out/cluster.exr" "$out/local.exr" --fail 0 > "$out/idiff.log" 2>&1 ||
  fail "cluster render differs from the local one: $(cat "$out/idiff.log")"
echo "ok: nytr-render --cluster is bit-identical to the local render"

# 8b. The effector through the cluster: path A's tiles, path C live's physical tiles, and nytr-render
# on a scene whose materials end in effect nodes (the nodes build the physical part, as the tool).
mkdir -p "$out/can"
cp "$root/pipelines/scenes/soda-can/"{soda-can.json,label.png} "$out/can/"
"$bin/nytr-mesh" -q "$root/pipelines/scenes/soda-can/soda-can.obj" -o "$out/can/soda-can.nyg"
"$bin/nytr-mesh" -q "$root/pipelines/scenes/soda-can/ground.obj" -o "$out/can/ground.nyg"
can_case() {  # can_case NAME TOOL ARGS...: the tool locally and through the cluster, compared bit for bit
  local name="$1" tool="$2"
  shift 2
  timeout 120 "$bin/$tool" -q "$out/can/soda-can.json" "$@" --threads 1 -o "$out/$name-local.exr" --no-preview
  timeout 120 "$bin/$tool" "$out/can/soda-can.json" "$@" --threads 1 -o "$out/$name-cluster.exr" --no-preview \
    --cluster "127.0.0.1:$(port 1)" -v 2> "$out/$name.log" || fail "$name through the cluster failed"
  grep -Eq "tcp://127.0.0.1:[0-9]+: [1-9][0-9]* results" "$out/$name.log" || fail "no $name task ran on a node"
  "$bin/nytr-idiff" "$out/$name-cluster.exr" "$out/$name-local.exr" --fail 0 > "$out/idiff.log" 2>&1 ||
    fail "$name through the cluster differs from the local one: $(cat "$out/idiff.log")"
}
can_case path-a nytr-effect --size 320x240 --tile-size 16
can_case path-c-live nytr-effect --live --size 160x120 --tile-size 16
can_case path-b-effect-scene nytr-render --size 160x120 --spp 2 --tile-size 16 --set film.effect_channels=true
echo "ok: nytr-effect (path A, path C live) and nytr-render on effect materials are bit-identical through the cluster"

# 8c. The two GI stage tools: photon batches and irradiance records on the nodes, the same files.
cp "$out/cornell.nyg" "$out/can/cornell-box.nyg"
printf '%s' '{"camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
  "film": {"width": 64, "height": 64}, "objects": [{"geometry": "cornell-box.nyg"}]}' > "$out/can/gi.json"
gi_case() {  # gi_case NAME TOOL EXT ARGS...
  local name="$1" tool="$2" ext="$3"
  shift 3
  timeout 120 "$bin/$tool" -q "$out/can/gi.json" "$@" --threads 1 -o "$out/$name-local.$ext"
  timeout 120 "$bin/$tool" "$out/can/gi.json" "$@" --threads 1 -o "$out/$name-cluster.$ext" \
    --cluster "127.0.0.1:$(port 1)" -v 2> "$out/$name.log" || fail "$name through the cluster failed"
  grep -Eq "tcp://127.0.0.1:[0-9]+: [1-9][0-9]* results" "$out/$name.log" || fail "no $name task ran on a node"
  cmp -s "$out/$name-local.$ext" "$out/$name-cluster.$ext" || fail "$name through the cluster wrote other bytes"
}
gi_case photons nytr-photons nyp --photons 40000 --caustic-photons 0
gi_case irradiance nytr-irradiance nyi --accuracy 0.5 --theta-samples 4
echo "ok: nytr-photons and nytr-irradiance write the same bytes through the cluster"

# 9. CURVE keys: a member with the cluster's keys works, a wrong key is refused with a clear error.
"$bin/polatsk-node" --make-keys "$out/keys" > /dev/null
"$bin/polatsk-node" --make-keys "$out/other" > /dev/null
node k "$(port 6)" --keys "$out/keys"
wait_members "$(port 6)" 1 --keys "$out/keys"
r="$(batch "${spin[@]}" --threads 1 --cluster "127.0.0.1:$(port 6)" --cluster-keys "$out/keys")"
[[ "$(digest "$r")" == "$ref_spin" ]] || fail "digest differs with CURVE"
set +e
timeout 30 "$bin/polatsk-batch" "${spin[@]}" --cluster "127.0.0.1:$(port 6)" --cluster-keys "$out/other" \
  > /dev/null 2> "$out/wrongkey.log"
code=$?
set -e
[[ $code -eq 1 ]] || fail "a wrong key gave exit $code, expected 1"
grep -q "no answer from tcp://127.0.0.1:$(port 6)" "$out/wrongkey.log" || fail "no clear error for a wrong key"
# The right cluster key but a member key nobody authorized: refused by the node, which says so.
mkdir "$out/intruder"
cp "$out/keys/cluster.public" "$out/keys/cluster.secret" "$out/other/member.public" "$out/other/member.secret" \
  "$out/other/authorized_keys" "$out/intruder/"
set +e
timeout 30 "$bin/polatsk-batch" "${spin[@]}" --cluster "127.0.0.1:$(port 6)" --cluster-keys "$out/intruder" \
  > /dev/null 2> "$out/intruder.log"
code=$?
set -e
[[ $code -eq 1 ]] || fail "an unauthorized member key gave exit $code, expected 1"
grep -q "refused a connection" "$out/k.log" || fail "the node did not log the refused key"
grep -q "no keys: loopback only" "$out/a.log" || fail "a node without keys does not say it is loopback only"
echo "ok: CURVE keys (wrong key refused)"

# 10. Loss, duplication and reordering: tc netem in a network namespace (skips itself, exit 77, where
# the machine has no namespaces or no netem).
set +e
bash "$root/tests/cluster/netem_test.sh" "$root" "$bin"
code=$?
set -e
[[ $code -eq 0 || $code -eq 77 ]] || fail "netem test"
echo "cluster tests ok"

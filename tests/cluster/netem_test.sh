#!/usr/bin/env bash
# Loss, duplication and reordering (tc netem) between the client and two nodes in a network
# namespace, over a veth pair; CURVE keys because the link is not loopback. Exit 77 = skipped (the
# machine allows no namespaces or has no netem). Usage: netem_test.sh SOURCE_DIR BIN_DIR
set -euo pipefail
root="$1" bin="$2"
ns="polatsk$$" host=veth$$a peer=veth$$b
out="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  ip link del "$host" 2>/dev/null || true
  ip netns del "$ns" 2>/dev/null || true
  rm -rf "$out"
}
trap cleanup EXIT
skip() { echo "skip: netem test: $*"; exit 77; }
ip netns add "$ns" 2>/dev/null || skip "cannot create a network namespace (needs CAP_NET_ADMIN)"
ip link add "$host" type veth peer name "$peer" 2>/dev/null || skip "cannot create a veth pair"
ip link set "$peer" netns "$ns"
ip addr add 10.77.$(($$ % 200)).1/24 dev "$host"
ip link set "$host" up
net=10.77.$(($$ % 200))
ip netns exec "$ns" ip addr add "$net.2/24" dev "$peer"
ip netns exec "$ns" ip link set "$peer" up
ip netns exec "$ns" ip link set lo up
tc qdisc add dev "$host" root netem loss 10% duplicate 10% delay 3ms 2ms reorder 25% 50% 2>/dev/null ||
  skip "tc netem is not available (kernel module sch_netem)"
ip netns exec "$ns" tc qdisc add dev "$peer" root netem loss 10% duplicate 10% delay 3ms 2ms reorder 25% 50%

"$bin/polatsk-node" --make-keys "$out/keys" > /dev/null
for p in 7101 7102; do
  join=()
  [[ $p == 7102 ]] && join=(--join "$net.2:7101")
  ip netns exec "$ns" "$bin/polatsk-node" --listen "$net.2:$p" --threads 1 --keys "$out/keys" "${join[@]}" \
    > "$out/node$p.log" 2>&1 &
  pids+=($!)
done
sleep 1
spin=(--kind spin --tasks 60 --micros 20000 --bytes 2000)
ref="$(timeout 120 "$bin/polatsk-batch" "${spin[@]}" --threads 1 | awk '{print $2}')"
got="$(timeout 120 "$bin/polatsk-batch" "${spin[@]}" --threads 1 --cluster "$net.2:7101" --cluster-keys "$out/keys" \
  -v 2> "$out/client.log" | awk '{print $2}')"
[[ "$got" == "$ref" ]] || { echo "netem: digest $got, expected $ref"; cat "$out/client.log"; exit 1; }
grep -Eq "tcp://$net.2:710[12]: [1-9][0-9]* results" "$out/client.log" || { echo "netem: no node got work"; exit 1; }
echo "netem: 10 % loss, 10 % duplication, reordering: identical"

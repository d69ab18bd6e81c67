#!/usr/bin/env bash
# The node's blob cache (polatsk/README.md, "Blobs"): --blob-cache MB bounds it, the least recently
# used blob no task holds is evicted with a line at -v, and a blob asked again after its eviction is
# fetched again (the results stay bit-identical to a local run). Bad values are usage errors (exit 2).
# Usage: blob_cache_test.sh SOURCE_DIR BIN_DIR
set -euo pipefail
root="$1" bin="$2"
# shellcheck source=lib.sh
source "$root/tests/cluster/lib.sh"

p=$((22000 + ($$ % 500) * 2))  # 22000-22999
batch() { timeout 120 "$bin/polatsk-batch" "$@"; }
digest() { awk '{print $2}' <<< "$1"; }

# 1. Usage: a whole number of MiB, at least 1; documented in --help.
for bad in 0 -1 abc 1.5 "" 99999999999; do
  set +e
  timeout 10 "$bin/polatsk-node" --listen "127.0.0.1:$p" --blob-cache "$bad" > "$out/bad.log" 2>&1
  code=$?
  set -e
  [[ $code -eq 2 ]] || fail "--blob-cache '$bad' exited $code, not 2 (usage)"
  grep -q -- "--blob-cache" "$out/bad.log" || fail "--blob-cache '$bad': the error does not name the option"
done
"$bin/polatsk-node" --help | grep -q -- "--blob-cache MB" || fail "--help does not describe --blob-cache"
echo "ok: bad --blob-cache values are usage errors"

# 2. Three blobs of 600 KiB, used in turn by one node thread under a 1 MiB bound: every task after
# the first evicts the blob before it (no task holds it any more) and fetches its own again.
"$bin/polatsk-node" --listen "127.0.0.1:$p" --threads 1 --blob-cache 1 -v > "$out/node.log" 2>&1 &
pids+=($!)
blob=(--kind blob --tasks 12 --blobs 3 --blob-kb 600 --micros 20000)
ref="$(digest "$(batch "${blob[@]}" --threads 1)")"
[[ "$ref" =~ ^[0-9a-f]{16}$ ]] || fail "no local digest"
sleep 0.5
grep -q "blob cache 1 MiB" "$out/node.log" || fail "the node does not log its blob cache bound"
r="$(batch "${blob[@]}" --no-local --cluster "127.0.0.1:$p" 2> "$out/client.log")"
[[ "$(digest "$r")" == "$ref" ]] || fail "cluster digest differs: $r (local $ref)"
fetched=$(grep -c "blob [0-9a-f]* fetched (614400 bytes)" "$out/node.log" || true)
evicted=$(grep -c "blob [0-9a-f]* evicted (614400 bytes, least recently used); the blob cache holds 614400 of 1048576 bytes" \
  "$out/node.log" || true)
[[ $fetched -eq 12 ]] || fail "expected 12 fetches (each blob again after its eviction), got $fetched"
[[ $evicted -eq 11 ]] || fail "expected 11 evictions, got $evicted"

# 3. The default bound (a quarter of RAM) holds all three: one fetch each, no eviction.
kill "${pids[0]}"
wait "${pids[0]}" 2>/dev/null || true
pids=()
"$bin/polatsk-node" --listen "127.0.0.1:$((p + 1))" --threads 1 -v > "$out/node2.log" 2>&1 &
pids+=($!)
sleep 0.5
r="$(batch "${blob[@]}" --no-local --cluster "127.0.0.1:$((p + 1))" 2> "$out/client2.log")"
[[ "$(digest "$r")" == "$ref" ]] || fail "cluster digest differs with the default bound: $r"
[[ $(grep -c "blob [0-9a-f]* fetched" "$out/node2.log" || true) -eq 3 ]] || fail "the default bound refetched"
! grep -q "evicted" "$out/node2.log" || fail "the default bound evicted"
echo "ok: LRU eviction past --blob-cache, evicted blobs fetched again, results identical"

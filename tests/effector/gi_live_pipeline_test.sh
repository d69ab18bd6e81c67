#!/usr/bin/env bash
# pipelines/gi.sh end to end at a tiny size, on the Cornell box and on the soda can (a scene whose
# materials end in effect nodes): photons -> cache -> nytr-render (photon_map, irrcache) ->
# nytr-effect --live over the same cache. Every file appears; on the box (no effect nodes: the
# effector passes the frame's beauty on) the live image is the irrcache render's, bit for bit; on
# the can it differs (the effects ran on the cached light); a re-run skips every stage.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export NYTR_BIN="$bin"
"$root/pipelines/gi.sh" "$root/pipelines/scenes/cornell-gi" "$out/box" 32x32 4 2> "$out/log1"
for f in cornell-gi.nyp cornell-gi.nyi cornell-gi-irrcache.exr cornell-gi-live.exr cornell-gi-live.png; do
  [[ -s "$out/box/$f" ]] || { echo "missing $f"; cat "$out/log1"; exit 1; }
done
grep -q "path C live" "$out/log1" || { echo "no live stage"; cat "$out/log1"; exit 1; }
"$bin/nytr-idiff" -q "$out/box/cornell-gi-live.exr" "$out/box/cornell-gi-irrcache.exr" --channels R,G,B,A --fail 0 \
  > "$out/diff" 2>&1 || { echo "live differs from the irrcache render"; cat "$out/diff"; exit 1; }
"$root/pipelines/gi.sh" "$root/pipelines/scenes/cornell-gi" "$out/box" 32x32 4 2> "$out/log2"
for f in cornell-gi.nyp cornell-gi.nyi cornell-gi-irrcache.exr cornell-gi-live.exr; do
  grep -q "$f is up to date" "$out/log2" || { echo "$f not skipped"; cat "$out/log2"; exit 1; }
done
"$root/pipelines/gi.sh" "$root/pipelines/scenes/soda-can" "$out/can" 32x24 4 2> "$out/log3" \
  || { echo "gi.sh failed on the soda can"; cat "$out/log3"; exit 1; }
[[ -s "$out/can/soda-can-live.exr" ]] || { echo "no live image of the can"; cat "$out/log3"; exit 1; }
if "$bin/nytr-idiff" -q "$out/can/soda-can-live.exr" "$out/can/soda-can-irrcache.exr" --channels R,G,B --fail 0.01 \
  > /dev/null 2>&1; then
  echo "the can's effects changed nothing"; exit 1
fi
echo "gi live pipeline ok"

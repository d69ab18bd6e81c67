#!/usr/bin/env bash
# pipelines/path-c.sh and retune.sh end to end on the soda can at a tiny size: the physical frame
# (with its light breakdown) and the effected frame appear, a re-run skips every stage, retune.sh
# re-runs only the effector with new effect parameters, and refuses a physical change.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export NYTR_BIN="$bin"
scene="$root/pipelines/scenes/soda-can"
"$root/pipelines/path-c.sh" "$scene" "$out" 64x48 2 2> "$out/log1"
for f in soda-can.nyg soda-can-physical.exr soda-can-physical.png soda-can-c.exr soda-can-c.png; do
  [[ -s "$out/$f" ]] || { echo "missing $f"; cat "$out/log1"; exit 1; }
done
"$bin/nytr-info" "$out/soda-can-physical.exr" | grep -q "fx.direct_diffuse" || { echo "no light breakdown in the frame"; exit 1; }
"$bin/nytr-info" "$out/soda-can-physical.exr" | head -1 | grep -q "part" && { echo "the frame has several parts (Blender cannot read those)"; exit 1; }
"$root/pipelines/path-c.sh" "$scene" "$out" 64x48 2 2> "$out/log2"
grep -q "soda-can-physical.exr is up to date" "$out/log2" || { echo "render not skipped"; cat "$out/log2"; exit 1; }
grep -q "soda-can-c.exr is up to date" "$out/log2" || { echo "effects not skipped"; cat "$out/log2"; exit 1; }
"$root/pipelines/retune.sh" "$scene" "$out" --set materials.can.nodes.toon.bands=5 2> "$out/log3"
grep -q "^+ .*nytr-render" "$out/log3" && { echo "retune rendered again"; cat "$out/log3"; exit 1; }
[[ -s "$out/soda-can-retuned.png" ]] || { echo "no retuned image"; cat "$out/log3"; exit 1; }
cmp -s "$out/soda-can-retuned.exr" "$out/soda-can-c.exr" && { echo "retuning changed nothing"; exit 1; }
if "$root/pipelines/retune.sh" "$scene" "$out" --set lights.0.intensity=1 2> "$out/log4"; then
  echo "a physical change was accepted"; exit 1
fi
grep -q "another scene\|different scene\|differs" "$out/log4" || { echo "no clear refusal"; cat "$out/log4"; exit 1; }
echo "path-c pipeline ok"

#!/usr/bin/env bash
# pipelines/path-a.sh end to end on the soda can: outputs appear, a re-run skips every stage, other
# settings re-render.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export NYTR_BIN="$bin"
scene="$root/pipelines/scenes/soda-can"
"$root/pipelines/path-a.sh" "$scene" "$out" 64x48 1 2> "$out/log1"
for f in soda-can.nyg ground.nyg soda-can-a.exr soda-can-a.png; do
  [[ -s "$out/$f" ]] || { echo "missing $f"; cat "$out/log1"; exit 1; }
done
grep -q "^+ .*nytr-mesh" "$out/log1" || { echo "nytr-mesh was not printed"; exit 1; }
grep -q "^+ .*nytr-effect" "$out/log1" || { echo "nytr-effect was not printed"; exit 1; }
"$root/pipelines/path-a.sh" "$scene" "$out" 64x48 1 2> "$out/log2"
grep -q "soda-can.nyg is up to date" "$out/log2" || { echo "mesh stage not skipped"; cat "$out/log2"; exit 1; }
grep -q "soda-can-a.exr is up to date" "$out/log2" || { echo "effect stage not skipped"; cat "$out/log2"; exit 1; }
"$root/pipelines/path-a.sh" "$scene" "$out" 64x48 2 2> "$out/log3"
grep -q "^+ .*nytr-effect.*--spp 2" "$out/log3" || { echo "changed spp did not re-render"; cat "$out/log3"; exit 1; }
"$bin/nytr-info" "$out/soda-can-a.exr" | grep -q "nytr/spp: 2" || { echo "the EXR is not the 2 spp render"; exit 1; }
echo "path-a pipeline ok"

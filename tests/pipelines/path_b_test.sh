#!/usr/bin/env bash
# pipelines/path-b.sh end to end on the Cornell box: outputs appear, a re-run skips both stages,
# other settings re-render.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export NYTR_BIN="$bin"
model="$root/pipelines/scenes/cornell-box/cornell-box.obj"
"$root/pipelines/path-b.sh" "$model" "$out" 4 32x32 2> "$out/log1"
for f in cornell-box.nyg cornell-box.exr cornell-box.png; do
  [[ -s "$out/$f" ]] || { echo "missing $f"; cat "$out/log1"; exit 1; }
done
grep -q "^+ .*nytr-mesh" "$out/log1" || { echo "nytr-mesh was not printed"; exit 1; }
"$root/pipelines/path-b.sh" "$model" "$out" 4 32x32 2> "$out/log2"
grep -q "cornell-box.nyg is up to date" "$out/log2" || { echo "mesh stage not skipped"; cat "$out/log2"; exit 1; }
grep -q "cornell-box.exr is up to date" "$out/log2" || { echo "render stage not skipped"; cat "$out/log2"; exit 1; }
"$root/pipelines/path-b.sh" "$model" "$out" 8 32x32 2> "$out/log3"
grep -q "^+ .*nytr-render.*--spp 8" "$out/log3" || { echo "changed spp did not re-render"; cat "$out/log3"; exit 1; }
"$bin/nytr-info" "$out/cornell-box.exr" | grep -q "nytr/spp: 8" || { echo "the EXR is not the 8 spp render"; exit 1; }
echo "path-b pipeline ok"

#!/usr/bin/env bash
# pipelines/gallery.sh end to end at a tiny size: outputs appear, a re-run skips every stage.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export NYTR_BIN="$bin"
"$root/pipelines/gallery.sh" "$out" 1 48x36 2> "$out/log1"
for f in sphere.nyg ground.nyg gallery.exr gallery.png; do
  [[ -s "$out/$f" ]] || { echo "missing $f"; cat "$out/log1"; exit 1; }
done
"$root/pipelines/gallery.sh" "$out" 1 48x36 2> "$out/log2"
grep -q "gallery.exr is up to date" "$out/log2" || { echo "render stage not skipped"; cat "$out/log2"; exit 1; }
grep -q "sphere.nyg is up to date" "$out/log2" || { echo "mesh stage not skipped"; cat "$out/log2"; exit 1; }
echo "gallery pipeline ok"

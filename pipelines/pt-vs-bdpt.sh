#!/usr/bin/env bash
# pt against bdpt at equal CPU time on the caustic scene: the bundled Cornell box with a glass sphere
# and a small ceiling light (pipelines/scenes/cornell-glass), side by side in one PNG.
#
# Usage: pipelines/pt-vs-bdpt.sh [-h|--help] [OUT_DIR] [BDPT_SPP] [SIZE]
#
# Arguments:
#   OUT_DIR     where the outputs go (default: out/pt-vs-bdpt)
#   BDPT_SPP    bdpt's samples per pixel (default: 256)
#   SIZE        image size WxH (default: 160x160)
# bdpt renders first, with "light_paths": 0.05 (a light subpath for one camera sample in 20: on this
# scene the camera's own noise dominates, modules/integrators/README.md); then pt renders a 16-spp
# pilot, and at the spp that gives it the CPU seconds bdpt took (whole nytr-render processes, all
# threads; corrected once by its own seconds per sample when it missed them by over 5 %).
# Environment:
#   NYTR_BIN    the tools' folder (default: build/bin)
#   THREADS     render threads (default: all)
#   FORCE=1     re-runs every stage (otherwise a stage whose output is newer than its inputs and was
#               made by the same command is skipped)
# Outputs: OUT_DIR/cornell-glass.nyg, bdpt.exr, pt.exr (multi-channel), their logs, and
# pt-vs-bdpt.png (pt left, bdpt right, sRGB); the last line printed gives both CPU times. Every
# command is printed before it runs. Exit codes: 2 usage, else the tools' own.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
tag=pt-vs-bdpt
positional 3 "$@"
out="${args[0]:-out/pt-vs-bdpt}"
spp="${args[1]:-256}"
size="${args[2]:-160x160}"
[[ "$spp" =~ ^[1-9][0-9]*$ ]] || { echo "$tag: BDPT_SPP must be a positive integer, got '$spp'" >&2; exit 2; }
[[ "$size" =~ ^[1-9][0-9]*x[1-9][0-9]*$ ]] || { echo "$tag: SIZE must be WxH, got '$size'" >&2; exit 2; }
bin="${NYTR_BIN:-$root/build/bin}"
threads="${THREADS:-0}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
scene_src="$root/pipelines/scenes/cornell-glass"

deps=("$scene_src/cornell-glass.obj" "$bin/nytr-mesh")
stamped "$out/cornell-glass.nyg" "$bin/nytr-mesh" "$scene_src/cornell-glass.obj" -o "$out/cornell-glass.nyg" -q
cp "$scene_src/scene.json" "$out/scene.json"

# CPU seconds of a render, from its log's last line ("cpu X s").
cpu_of() { sed -n 's/.*; cpu \([0-9.]*\) s.*/\1/p' "$1" | tail -1; }
render() {  # render NAME ARGS...: OUT_DIR/NAME.exr, its log OUT_DIR/NAME.log
  local name="$1"; shift
  run "$bin/nytr-render" "$out/scene.json" --size "$size" --threads "$threads" --no-preview --seed 0 \
    -o "$out/$name.exr" "$@" 2> "$out/$name.log" || { cat "$out/$name.log" >&2; return 1; }
}

render bdpt --integrator bdpt --set integrator.light_paths=0.05 --spp "$spp"
bdpt_cpu="$(cpu_of "$out/bdpt.log")"
render pt-pilot --integrator pt --spp 16
pt_spp="$(awk -v b="$bdpt_cpu" -v p="$(cpu_of "$out/pt-pilot.log")" 'BEGIN { n = int(16 * b / p + 0.5); print n < 1 ? 1 : n }')"
render pt --integrator pt --spp "$pt_spp"
# Once more if pt missed bdpt's time by over 5 % (the pilot's fixed costs, a loaded machine).
again="$(awk -v b="$bdpt_cpu" -v p="$(cpu_of "$out/pt.log")" -v n="$pt_spp" \
  'BEGIN { m = int(n * b / p + 0.5); if (m < 1) m = 1; d = m - n; if (d < 0) d = -d; print (d > 0.05 * n) ? m : "" }')"
if [[ -n "$again" ]]; then
  pt_spp="$again"
  render pt --integrator pt --spp "$pt_spp"
fi
rm -f "$out/pt-pilot.exr"
run oiiotool "$out/pt.exr" --ch R,G,B "$out/bdpt.exr" --ch R,G,B --mosaic 2x1 --colorconvert linear sRGB -d uint8 \
  -o "$out/pt-vs-bdpt.png"
echo "$tag: pt $pt_spp spp, cpu $(cpu_of "$out/pt.log") s (left); bdpt $spp spp, cpu $bdpt_cpu s (right): $out/pt-vs-bdpt.png"

#!/usr/bin/env bash
# Cornell box: nytr vs Blender Cycles (CPU path tracing), same scene, camera and settings.
#
#   benchmarks/cornell_vs_cycles.sh [--spp N] [--size WxH] [--threads N] [--out DIR] [--rounds N]
#                                   [--no-cycles] [--no-nytr] [--no-verify]
#   benchmarks/cornell_vs_cycles.sh --reference [--reference-spp N]
#
# Renders pipelines/scenes/cornell-box at 256x256, 1024 spp (defaults) with
#  * Cycles (blender -b, benchmarks/cycles_cornell.py): wall time of bpy.ops.render.render alone
#    (time.perf_counter inside Blender) and of the whole blender process;
#  * nytr, when build/bin/nytr-render exists: nytr-mesh OBJ -> .nyg, then nytr-render's quick form;
#    wall time of the nytr-render process (includes loading and BVH build, so the ratio below is, if
#    anything, unfavourable to nytr).
# --rounds N (default 1) renders N times with each, alternating Cycles and nytr, and prints each
# round's figures and the median of the rounds' ratios: the cores are shared with other guests whose
# load changes within minutes, and pairing each Cycles render with the nytr render right after it
# keeps one busy period from falling on one renderer only.
# With a reference image OUT/reference.exr (made by --reference: nytr at 65536 spp, seed 7, so its
# noise is independent of the compared render's at seed 0), prints the RMSE
# of each against it (oiiotool --diff on R,G,B; nytr-idiff's own report too when it is built).
#
# Output (stdout):
#   cycles: wall X s, samples/s Y
#   nytr: wall X s, samples/s Y
#   rmse vs reference: cycles E, nytr E
#   throughput ratio nytr/cycles: R
#   (with --rounds N > 1, per round "round I: ..." and "median over N rounds: ...")
# Logs of each run are in OUT/*.log. Exit: 0 ok, 1 a render failed, 2 usage error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"

spp=1024
size=256x256
threads="$(nproc)"
out=out/bench
reference=0
rounds=1
reference_spp=65536
reference_seed=7
do_cycles=1
do_nytr=1
verify=--verify
scene_obj=pipelines/scenes/cornell-box/cornell-box.obj
cam_pos=278,273,-800
cam_look=278,273,0
cam_up=0,1,0
fov=39.3077
blender="${BLENDER:-blender}"
bin="${NYTR_BIN:-build/bin}"

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
die_usage() { echo "cornell_vs_cycles.sh: $*" >&2; usage >&2; exit 2; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --spp) spp="${2:?}"; shift 2 ;;
    --size) size="${2:?}"; shift 2 ;;
    --threads) threads="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --rounds) rounds="${2:?}"; shift 2 ;;
    --reference) reference=1; shift ;;
    --reference-spp) reference_spp="${2:?}"; shift 2 ;;
    --no-cycles) do_cycles=0; shift ;;
    --no-nytr) do_nytr=0; shift ;;
    --no-verify) verify=; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die_usage "unknown argument '$1'" ;;
  esac
done
[[ "$spp" =~ ^[0-9]+$ && "$threads" =~ ^[0-9]+$ && "$reference_spp" =~ ^[0-9]+$ && "$rounds" =~ ^[1-9][0-9]*$ ]] \
  || die_usage "--spp, --threads, --rounds and --reference-spp take positive integers"
[[ "$size" =~ ^([0-9]+)x([0-9]+)$ ]] || die_usage "--size takes WxH, e.g. 256x256"
width="${BASH_REMATCH[1]}"
height="${BASH_REMATCH[2]}"
mkdir -p "$out"

now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.${2:-3}f\", $1 }"; }
samples=$((width * height * spp))

# nytr: OBJ -> .nyg (once per run), then the quick-form render.
nytr_mesh() {
  "$bin/nytr-mesh" "$scene_obj" -o "$out/cornell.nyg"
}
nytr_render() {  # spp output.exr [more nytr-render arguments]
  "$bin/nytr-render" "$out/cornell.nyg" --camera-pos "$cam_pos" --camera-look "$cam_look" \
    --camera-up "$cam_up" --fov "$fov" --size "${width}x${height}" --spp "$1" \
    --threads "$threads" -o "$2" "${@:3}"
}

# ---------------------------------------------------------------- reference mode (hook)
if [[ $reference -eq 1 ]]; then
  [[ -x "$bin/nytr-render" && -x "$bin/nytr-mesh" ]] \
    || { echo "cornell_vs_cycles.sh: --reference needs $bin/nytr-mesh and $bin/nytr-render" >&2; exit 1; }
  nytr_mesh
  t0=$(now)
  # Another seed than the compared render's (0): the reference's first samples must not be that
  # render's samples, or nytr's error against it would look smaller than it is.
  nytr_render "$reference_spp" "$out/reference.exr" --seed "$reference_seed" 2> >(tee "$out/reference.log" >&2)
  t1=$(now)
  echo "reference: $out/reference.exr, ${width}x${height}, $reference_spp spp, wall $(calc "$t1 - $t0") s"
  exit 0
fi

# ---------------------------------------------------------------- Cycles
cycles_wall=
run_cycles() {
  echo "cycles: $("$blender" --version 2>/dev/null | head -n1), ${width}x${height}, $spp spp, $threads threads" >&2
  t0=$(now)
  if ! "$blender" -b --factory-startup -t "$threads" --python-exit-code 1 \
       -P benchmarks/cycles_cornell.py -- "$out/cycles.exr" "$spp" "$threads" "$width" "$height" \
       --obj "$scene_obj" --camera-pos "$cam_pos" --camera-look "$cam_look" --camera-up "$cam_up" \
       --fov "$fov" $verify >"$out/cycles.log" 2>&1; then
    tail -n 20 "$out/cycles.log" >&2
    echo "cornell_vs_cycles.sh: Cycles render failed (log: $out/cycles.log)" >&2
    exit 1
  fi
  t1=$(now)
  grep '^cycles_cornell: verify' "$out/cycles.log" >&2 || true
  result="$(grep '^CYCLES_RESULT' "$out/cycles.log")"
  cycles_wall="$(sed -E 's/.*render_wall_s=([0-9.]+).*/\1/' <<<"$result")"
  cycles_proc="$(calc "$t1 - $t0")"
  cycles_sps="$(calc "$samples / $cycles_wall" 0)"
  cycles_cpu="$(sed -E 's/.*render_cpu_s=([0-9.]+).*/\1/' <<<"$result")"
  echo "cycles: wall $cycles_wall s, samples/s $cycles_sps"
  # CPU time of the render (all threads): on a shared machine, cpu/wall < threads means contention
  echo "cycles: render cpu $cycles_cpu s ($(calc "$cycles_cpu / $cycles_wall" 2) of $threads threads busy on average)"
  echo "cycles: process wall $cycles_proc s (Blender start-up, scene build, checks, render, EXR write), samples/s $(calc "$samples / $cycles_proc" 0)"
}

# ---------------------------------------------------------------- nytr
nytr_wall=
run_nytr() {
  t0=$(now)
  # the renderer prints its own figures on stderr: shown, and kept in the log
  nytr_render "$spp" "$out/nytr.exr" 2> >(tee "$out/nytr.log" >&2)
  t1=$(now)
  nytr_wall="$(calc "$t1 - $t0")"
  echo "nytr: wall $nytr_wall s, samples/s $(calc "$samples / $nytr_wall" 0)"
  nytr_render_wall="$(sed -nE 's/.*: render ([0-9.]+) s .*/\1/p' "$out/nytr.log" | tail -n 1)"
  nytr_cpu="$(sed -nE 's/.*; cpu ([0-9.]+) s.*/\1/p' "$out/nytr.log" | tail -n 1)"
  nytr_rays="$(sed -nE 's/.* ([0-9.]+) Mrays\/s.*/\1/p' "$out/nytr.log" | tail -n 1)"
  [[ -n "$nytr_render_wall" ]] && echo "nytr: render wall $nytr_render_wall s, samples/s $(calc "$samples / $nytr_render_wall" 0), rays/s ${nytr_rays}M"
  [[ -n "$nytr_cpu" ]] && echo "nytr: render cpu $nytr_cpu s ($(calc "$nytr_cpu / $nytr_render_wall" 2) of $threads threads busy on average)"
  return 0
}

# ---------------------------------------------------------------- the rounds
if [[ $do_nytr -eq 1 && -x "$bin/nytr-render" ]]; then
  [[ -x "$bin/nytr-mesh" ]] || { echo "cornell_vs_cycles.sh: $bin/nytr-mesh missing" >&2; exit 1; }
  t0=$(now)
  nytr_mesh 2> >(tee "$out/nytr-mesh.log" >&2)
  t1=$(now)
  echo "nytr-mesh: wall $(calc "$t1 - $t0") s" >&2
elif [[ $do_nytr -eq 1 ]]; then
  echo "nytr: skipped ($bin/nytr-render not built)" >&2
  do_nytr=0
fi
if [[ $do_cycles -eq 1 ]]; then
  command -v "$blender" >/dev/null || { echo "cornell_vs_cycles.sh: '$blender' not found" >&2; exit 1; }
fi
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "n/a"; else if (NR % 2) print v[(NR + 1) / 2]; else printf "%.3f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ratios_wall=
ratios_cpu=
for ((round = 1; round <= rounds; ++round)); do
  [[ $rounds -gt 1 ]] && echo "round $round of $rounds" >&2
  [[ $do_cycles -eq 1 ]] && run_cycles
  [[ $do_nytr -eq 1 ]] && run_nytr
  if [[ -n "$cycles_wall" && -n "$nytr_wall" ]]; then
    r_wall="$(calc "$cycles_wall / $nytr_wall")"
    r_cpu=n/a
    [[ -n "${nytr_cpu:-}" && -n "${cycles_cpu:-}" ]] && r_cpu="$(calc "$cycles_cpu / $nytr_cpu")"
    ratios_wall+="$r_wall"$'\n'
    [[ $r_cpu != n/a ]] && ratios_cpu+="$r_cpu"$'\n'
    [[ $rounds -gt 1 ]] && echo "round $round: cycles $cycles_wall s, nytr $nytr_wall s, ratio $r_wall, cpu-per-sample ratio $r_cpu"
  fi
done

# ---------------------------------------------------------------- image comparison
rmse() {  # image reference -> RMS error over R,G,B (oiiotool exits 1 when images differ)
  # identical images print only "PASS": RMSE 0
  { oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --diff 2>&1 || true; } \
    | awk '/RMS error/ { e = $NF } /^PASS/ && e == "" { e = 0 } END { print (e == "" ? "n/a" : e) }'
}
mean_rgb() {
  oiiotool "$1" --ch R,G,B --printstats 2>&1 | awk '/Stats Avg/ { print $3, $4, $5 }'
}
images=()
[[ -n "$cycles_wall" && -f "$out/cycles.exr" ]] && images+=(cycles)
[[ -n "$nytr_wall" && -f "$out/nytr.exr" ]] && images+=(nytr)
for name in "${images[@]}"; do
  echo "$name: mean RGB $(mean_rgb "$out/$name.exr")"
done
if [[ ${#images[@]} -eq 2 ]]; then
  echo "rmse nytr vs cycles: $(rmse "$out/nytr.exr" "$out/cycles.exr")"
fi
if [[ -f "$out/reference.exr" && ${#images[@]} -gt 0 ]]; then
  echo "reference: mean RGB $(mean_rgb "$out/reference.exr")"
  line="rmse vs reference:"
  for name in "${images[@]}"; do
    line+=" $name $(rmse "$out/$name.exr" "$out/reference.exr"),"
    if [[ -x "$bin/nytr-idiff" ]]; then
      echo "nytr-idiff $name vs reference:" >&2
      "$bin/nytr-idiff" "$out/$name.exr" "$out/reference.exr" >&2 || true
    fi
  done
  echo "${line%,}"
fi

# ---------------------------------------------------------------- ratio
if [[ -n "$cycles_wall" && -n "$nytr_wall" ]]; then
  if [[ $rounds -gt 1 ]]; then
    echo "median over $rounds rounds: throughput ratio nytr/cycles $(printf '%s' "$ratios_wall" | median), render cpu time per sample $(printf '%s' "$ratios_cpu" | median)"
  fi
  # the last round:
  # nytr: whole nytr-render process; Cycles: render call only (Blender start-up excluded)
  echo "throughput ratio nytr/cycles: $(calc "$cycles_wall / $nytr_wall")"
  echo "throughput ratio nytr/cycles (whole processes): $(calc "$cycles_proc / $nytr_wall")"
  # On a shared machine wall time depends on what else runs; CPU time per sample much less so.
  [[ -n "${nytr_cpu:-}" && -n "${cycles_cpu:-}" ]] && \
    echo "throughput ratio nytr/cycles (render cpu time per sample): $(calc "$cycles_cpu / $nytr_cpu")"
else
  echo "throughput ratio nytr/cycles: n/a (needs both renders)"
fi

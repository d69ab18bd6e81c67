#!/usr/bin/env bash
# benchmarks/cornell_vs_cycles.sh end to end with the real nytr tools and a stand-in for Blender
# (it writes a constant image and reports a fixed render time): --rounds N renders N times with
# each, prints every round's ratio and their median; bad arguments exit 2.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cat > "$out/blender" <<'FAKE'
#!/usr/bin/env bash
# Stand-in for `blender -b ... -P cycles_cornell.py -- OUT SPP THREADS W H ...`.
if [[ "${1:-}" == --version ]]; then echo "Blender (test stand-in)"; exit 0; fi
while [[ $# -gt 0 && "$1" != -- ]]; do shift; done
shift
exr="$1" spp="$2" threads="$3" w="$4" h="$5"
oiiotool --pattern constant:color=0.2,0.1,0.05 "${w}x${h}" 3 -o "$exr"
echo "CYCLES_RESULT render_wall_s=1.500 render_cpu_s=3.000 samples=$((w * h * spp)) width=$w height=$h spp=$spp threads=$threads"
FAKE
chmod +x "$out/blender"
export BLENDER="$out/blender" NYTR_BIN="$bin"
"$root/benchmarks/cornell_vs_cycles.sh" --spp 2 --size 32x32 --threads 1 --rounds 3 --no-verify --out "$out/bench" \
  > "$out/stdout" 2> "$out/stderr" || { cat "$out/stdout" "$out/stderr"; exit 1; }
[[ $(grep -c '^round [123]: cycles 1.500 s, nytr ' "$out/stdout") -eq 3 ]] || { echo "not three rounds"; cat "$out/stdout"; exit 1; }
for f in nytr.exr cycles.exr cornell.nyg; do [[ -s "$out/bench/$f" ]] || { echo "missing $f"; exit 1; }; done
# The median line is the middle one of the three round ratios.
expected="$(sed -nE 's/^round [0-9]+: .*, ratio ([0-9.]+),.*/\1/p' "$out/stdout" | sort -g | sed -n 2p)"
got="$(sed -nE 's/^median over 3 rounds: throughput ratio nytr\/cycles ([0-9.]+),.*/\1/p' "$out/stdout")"
[[ -n "$expected" && "$got" == "$expected" ]] || { echo "median '$got', expected '$expected'"; cat "$out/stdout"; exit 1; }
grep -q '^rmse nytr vs cycles: [0-9]' "$out/stdout" || { echo "no RMSE between the two"; cat "$out/stdout"; exit 1; }
# --rounds takes a positive integer.
set +e
"$root/benchmarks/cornell_vs_cycles.sh" --rounds 0 --out "$out/bench" > /dev/null 2> "$out/err0"
rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q -- '--rounds' "$out/err0" || { echo "--rounds 0: exit $rc"; cat "$out/err0"; exit 1; }
echo "cycles benchmark script ok"

#!/usr/bin/env bash
# pipelines/geodata.sh end to end on the real SRTM crop (tests/geodata/data): every output appears,
# the GeoTIFF lays over the DEM (same corners and CRS through gdalinfo), a re-run skips every stage,
# other settings redo only what they change, bad arguments are usage errors.
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export NYTR_BIN="$bin"
dem="$root/tests/geodata/data/srtmgl3_indian_peaks.asc"
fail() { echo "FAIL: $*"; for l in "$out"/log*; do echo "== $l"; cat "$l"; done; exit 1; }

"$root/pipelines/geodata.sh" "$dem" -o "$out" --size 48 --spp 2 2> "$out/log1"
n=srtmgl3_indian_peaks
for f in $n.nyh $n-map.exr $n-map.png $n-map.tif $n-hillshade.exr $n-hillshade.png $n-oblique.exr $n-oblique.png $n-map.json $n-oblique.json; do
  [[ -s "$out/$f" ]] || fail "missing $f"
done
grep -q "^+ .*nytr-heightmap .*srtmgl3_indian_peaks.asc" "$out/log1" || fail "nytr-heightmap was not printed"
grep -q "^+ .*nytr-render .*-map.json .*--geotiff" "$out/log1" || fail "the map render was not printed"
grep -q "^+ .*nytr-render .*-oblique.json" "$out/log1" || fail "the oblique render was not printed"

# The map view covers the DEM's footprint: the same west and east edges, north and south within
# half a pixel (square pixels over a raster whose aspect is not a whole number of them), and the CRS.
corners() { gdalinfo "$1" | sed -nE 's/^(Upper Left|Lower Right) *\( *([-0-9.]+), *([-0-9.]+)\).*/\2 \3/p' | tr '\n' ' '; }
pixel() { gdalinfo "$1" | sed -nE 's/^Pixel Size = \(([-0-9.]+),([-0-9.]+)\)/\1 \2/p'; }
read -r dx0 dy0 dx1 dy1 <<< "$(corners "$dem")"
read -r mx0 my0 mx1 my1 <<< "$(corners "$out/$n-map.tif")"
read -r _ py <<< "$(pixel "$out/$n-map.tif")"
awk -v a="$dx0" -v b="$mx0" -v c="$dx1" -v d="$mx1" -v e="$dy0" -v f="$my0" -v g="$dy1" -v h="$my1" -v p="$py" \
  'function abs(x) { return x < 0 ? -x : x }
   BEGIN { exit !(abs(a - b) < 1e-7 && abs(c - d) < 1e-7 && abs(e - f) <= abs(p) / 2 + 1e-7 && abs(g - h) <= abs(p) / 2 + 1e-7) }' ||
  fail "the map does not cover the DEM: $dx0 $dy0 $dx1 $dy1 vs $mx0 $my0 $mx1 $my1 (pixel $py)"
gdalinfo "$out/$n-map.tif" | grep -q 'GEOGCRS\["WGS 84"' || fail "the GeoTIFF has no WGS 84 CRS"
"$bin/nytr-info" "$out/$n-map.exr" | grep -q "nytr/spp: 2" || fail "the map EXR is not the 2 spp render"
# Hypsometric tints by default, over the DEM's height range (2186 .. 3326 m).
grep -q '"type": "ramp", "input": "h", "min": 2186, "max": 3326, "preset": "hypsometric"' "$out/$n-map.json" || fail "no hypsometric ramp"

# A second run does nothing; a new sun re-renders both views but not the heightmap; a new
# exaggeration redoes everything.
"$root/pipelines/geodata.sh" "$dem" -o "$out" --size 48 --spp 2 2> "$out/log2"
grep -q "$n.nyh is up to date" "$out/log2" || fail "heightmap stage not skipped"
grep -q "$n-map.exr is up to date" "$out/log2" || fail "map render not skipped"
grep -q "$n-oblique.exr is up to date" "$out/log2" || fail "oblique render not skipped"
grep -q "$n-hillshade.exr is up to date" "$out/log2" || fail "hillshade (path A) not skipped"
! grep -q "^+ " "$out/log2" || fail "the second run ran something"
"$root/pipelines/geodata.sh" "$dem" -o "$out" --size 48 --spp 2 --sun 90,20 2> "$out/log3"
grep -q "$n.nyh is up to date" "$out/log3" || fail "a new sun rebuilt the heightmap"
[[ "$(grep -c '^+ .*nytr-render' "$out/log3")" == 2 ]] || fail "a new sun did not re-render both views"
grep -q '"azimuth": 90, "elevation": 20' "$out/$n-map.json" || fail "the scene does not have the new sun"
"$root/pipelines/geodata.sh" "$dem" -o "$out" --size 48 --spp 2 --exaggeration 2 --view map 2> "$out/log4"
grep -q "^+ .*nytr-heightmap .*--exaggeration 2" "$out/log4" || fail "a new exaggeration did not rebuild the heightmap"
grep -q "^+ .*nytr-render .*-map.json" "$out/log4" || fail "a new heightmap did not re-render the map"
! grep -q "oblique" "$out/log4" || fail "--view map rendered the oblique view"
"$bin/nytr-info" "$out/$n.nyh" | grep -q "exaggeration: 2" || fail "the heightmap is not exaggerated"
# The sun by place and time (the DEM's own location, a summer afternoon in Colorado, UTC-6).
"$root/pipelines/geodata.sh" "$dem" -o "$out" --size 48 --spp 2 --view map --sun-at 40.19,-105.5,2024-07-01,15:00,-6 2> "$out/log5"
grep -q '"latitude": 40.19, "longitude": -105.5, "date": "2024-07-01", "time": "15:00", "utc_offset": -6' "$out/$n-map.json" ||
  fail "--sun-at did not reach the scene"
"$root/pipelines/geodata.sh" "$dem" -o "$out" --size 48 --spp 2 --view map --tint plain 2> "$out/log5b"
grep -q '"color": \[0.42, 0.40, 0.34\]' "$out/$n-map.json" || fail "--tint plain did not reach the scene"

# Usage errors: exit 2, nothing run.
for args in "" "$dem --view sideways" "$dem --tint purple" "$dem --sun 45" "$dem --spp 0" "$dem --bogus" "$dem $dem"; do
  set +e
  # shellcheck disable=SC2086
  "$root/pipelines/geodata.sh" $args -o "$out/bad" 2> "$out/log6"
  code=$?
  set -e
  [[ "$code" == 2 ]] || fail "'$args' exited with $code, not 2"
  [[ ! -e "$out/bad" ]] || fail "'$args' wrote output"
done
set +e
"$root/pipelines/geodata.sh" "$out/none.asc" -o "$out/bad" 2> "$out/log7"
code=$?
set -e
[[ "$code" == 3 ]] || fail "a missing DEM exited with $code, not 3"
# The oblique view frames all four corners of the DEM's box (issue 15): the eight corners at the
# lowest and highest height project inside the image, for this long DEM and for a tall one.
in_view() {  # in_view SCENE.json NYH
  python3 - "$1" "$("$bin/nytr-info" "$2")" <<'PY'
import json, math, re, sys
scene, info = json.load(open(sys.argv[1])), sys.argv[2]
W, H = map(int, re.search(r"size: +(\d+) x (\d+)", info).groups())
sx, sy = map(float, re.search(r"spacing: +([\d.e+-]+) m east, ([\d.e+-]+) m north", info).groups())
lo, hi = map(float, re.search(r"heights: +([\d.e+-]+) \.\. ([\d.e+-]+)", info).groups())
k = float(re.search(r"exaggeration: +([\d.e+-]+)", info).group(1))
cam, film = scene["camera"], scene["film"]
p, t, up = [cam[n] for n in ("position", "look_at", "up")]
f = [t[i] - p[i] for i in range(3)]; n = math.sqrt(sum(x * x for x in f)); f = [x / n for x in f]
r = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]]
n = math.sqrt(sum(x * x for x in r)); r = [x / n for x in r]
u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]]
tv = math.tan(math.radians(cam["fov"]) / 2); th = tv * film["width"] / film["height"]
for x in (0, (W - 1) * sx):
    for y in (0, (H - 1) * sy):
        for z in (lo * k, hi * k):
            d = [x - p[0], y - p[1], z - p[2]]
            zc = sum(d[i] * f[i] for i in range(3))
            xc, yc = sum(d[i] * r[i] for i in range(3)), sum(d[i] * u[i] for i in range(3))
            assert zc > 0 and abs(xc) <= th * zc and abs(yc) <= tv * zc, ("corner out of view", x, y, z)
PY
}
in_view "$out/$n-oblique.json" "$out/$n.nyh" || fail "the oblique view cuts off a corner of the DEM"
# A tall DEM (44 x 144, the crop turned) and a low one: 2 m of relief over 100 x 60 samples of 30 m
# (auto exaggeration), with sea at 0 m in its west (water colour).
python3 - "$dem" "$out/tall.asc" "$out/coast.asc" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
head, rows = lines[:6], [l.split() for l in lines[6:] if l.strip()]
cols = [[rows[y][x] for y in range(len(rows))] for x in range(len(rows[0]))]
with open(sys.argv[2], "w") as f:
    f.write("ncols %d\nnrows %d\nxllcorner 0\nyllcorner 0\ncellsize 30\nNODATA_value -9999\n" % (len(cols[0]), len(cols)))
    for c in cols: f.write(" ".join(c) + "\n")
with open(sys.argv[3], "w") as f:
    f.write("ncols 100\nnrows 60\nxllcorner 0\nyllcorner 0\ncellsize 30\nNODATA_value -9999\n")
    for y in range(60):
        f.write(" ".join("0" if x < 30 else "%.2f" % (2.0 * (x - 30) / 70 + 0.3 * ((x * 7 + y * 3) % 5) / 4) for x in range(100)) + "\n")
PY
"$root/pipelines/geodata.sh" "$out/tall.asc" -o "$out/tall" --size 32 --spp 1 --view oblique 2> "$out/log8" || fail "tall DEM"
in_view "$out/tall/tall-oblique.json" "$out/tall/tall.nyh" || fail "the oblique view cuts off a corner of the tall DEM"
"$root/pipelines/geodata.sh" "$out/coast.asc" -o "$out/coast" --size 64 --spp 2 --view both 2> "$out/log9" || fail "coast DEM"
grep -q "low relief .*vertical exaggeration [0-9.]*" "$out/log9" || fail "low relief not exaggerated (or not said)"
"$bin/nytr-info" "$out/coast/coast.nyh" | grep -q "exaggeration: 1$" && fail "the low DEM was not exaggerated"
in_view "$out/coast/coast-oblique.json" "$out/coast/coast.nyh" || fail "the oblique view cuts off a corner of the low DEM"
grep -q "at or below 0 m are coloured as water" "$out/log9" || fail "no water announced"
grep -q "stage 1/3" "$out/log9" && grep -q "rendering" "$out/log9" || fail "no progress shown"
# The map's west (sea) is blue, its east (land) is not.
python3 - "$out/coast/coast-map.exr" <<'PY' || fail "the sea is not coloured as water"
import subprocess, sys
def mean(x0, x1):
    out = subprocess.run(["oiiotool", sys.argv[1], "--cut", "%dx20+%d+10" % (x1 - x0, x0), "--ch", "R,G,B",
                          "--printstats"], capture_output=True, text=True).stdout
    for line in out.splitlines():
        if "Stats Avg:" in line:
            return [float(v) for v in line.split(":")[1].split()[:3]]
sea, land = mean(2, 14), mean(40, 60)
assert sea[2] > sea[0] * 1.5, ("sea", sea)
assert not land[2] > land[0] * 1.5, ("land", land)
PY
echo "geodata pipeline ok"

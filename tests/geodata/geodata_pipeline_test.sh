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
echo "geodata pipeline ok"

#!/usr/bin/env bash
# Geodata, paths B and A — a DEM through nytr-heightmap into a .nyh, then nytr-render under a physical sky
# and sun: a top-down orthographic map view (EXR, PNG preview and a GeoTIFF with the DEM's
# georeference, to lay over the source in a GIS) and a perspective oblique view from the south.
#
# Usage: pipelines/geodata.sh [-h|--help] DEM [options]
#
#   -o, --out DIR         output directory (default: out/geodata)
#   --view map|oblique|both   which renders (default: both)
#   --size W              image width in pixels (default: 512; the map's height follows the DEM)
#   --spp N               samples per pixel (default: 64)
#   --exaggeration K      vertical exaggeration (default: auto: 1, or more for low relief, so
#                         that the relief is at least 1/12 of the DEM's diagonal in the oblique
#                         view, at most 10; the value chosen is printed)
#   --sea-level M         heights at or below M metres are water, coloured as such (default: 0)
#   --sun AZ,EL           sun azimuth (clockwise from north) and elevation, degrees (default: 315,35)
#   --sun-at LAT,LON,DATE,TIME,UTC_OFFSET   sun placed by the solar-position algorithm instead,
#                         e.g. 46.5,8.0,2024-06-21,16:00,2
#   --turbidity T         sky turbidity (default: 3)
#   --exposure S          the sky's scale: daylight radiance times S (default: 0.02)
#   --tint hypsometric|plain  ground colour: elevation tints over the DEM's height range, or one
#                         grey-brown (default: hypsometric)
#
# Writes OUT/NAME.nyh, OUT/NAME-map.{exr,png,tif} (path B), OUT/NAME-hillshade.{exr,png} (path A:
# the effector's Whitted tracer on the map view), OUT/NAME-oblique.{exr,png} and the scene files
# OUT/NAME-{map,oblique}.json. The oblique view frames all four corners of the DEM whatever its
# shape. Each stage says what it does, and the tools show their progress. NYTR_BIN points at the tools (default: build/bin). A stage whose
# output is newer than its inputs (and was made by the same command) is skipped; FORCE=1 redoes
# everything. Every command is printed before it runs.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${NYTR_BIN:-$root/build/bin}"
help() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed -e '$d' -e 's/^# \{0,1\}//'; exit 0; }
die() { echo "geodata: $*" >&2; exit 2; }

dem="" out="$root/out/geodata" view=both size=512 spp=64 exaggeration=auto sea_level=0 sun="315,35" sun_at="" turbidity=3 exposure=0.02
tint=hypsometric
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) help ;;
    -o|--out) out="${2:?}"; shift 2 ;;
    --view) view="${2:?}"; shift 2 ;;
    --size) size="${2:?}"; shift 2 ;;
    --spp) spp="${2:?}"; shift 2 ;;
    --exaggeration) exaggeration="${2:?}"; shift 2 ;;
    --sea-level) sea_level="${2:?}"; shift 2 ;;
    --sun) sun="${2:?}"; shift 2 ;;
    --sun-at) sun_at="${2:?}"; shift 2 ;;
    --turbidity) turbidity="${2:?}"; shift 2 ;;
    --exposure) exposure="${2:?}"; shift 2 ;;
    --tint) tint="${2:?}"; shift 2 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) [[ -z "$dem" ]] || die "one DEM only (got '$dem' and '$1')"; dem="$1"; shift ;;
  esac
done
[[ -n "$dem" ]] || die "no DEM given (see --help)"
[[ -f "$dem" ]] || { echo "geodata: $dem: no such file" >&2; exit 3; }
case "$view" in map|oblique|both) ;; *) die "--view takes map, oblique or both (got '$view')" ;; esac
case "$tint" in hypsometric|plain) ;; *) die "--tint takes hypsometric or plain (got '$tint')" ;; esac
[[ "$size" =~ ^[0-9]+$ && "$size" -ge 8 ]] || die "--size takes a width of at least 8 pixels (got '$size')"
[[ "$spp" =~ ^[0-9]+$ && "$spp" -ge 1 ]] || die "--spp takes a positive integer (got '$spp')"
num='-?[0-9]+([.][0-9]*)?'
[[ ( "$exaggeration" == auto || "$exaggeration" =~ ^$num$ ) && "$turbidity" =~ ^$num$ && "$exposure" =~ ^$num$ && "$sea_level" =~ ^$num$ ]] ||
  die "--exaggeration (or auto), --sea-level, --turbidity and --exposure take numbers"
if [[ -n "$sun_at" ]]; then
  IFS=, read -r lat lon date time utc extra <<< "$sun_at"
  [[ -n "${utc:-}" && -z "${extra:-}" ]] || die "--sun-at takes LAT,LON,DATE,TIME,UTC_OFFSET (got '$sun_at')"
  sun_json="{\"latitude\": $lat, \"longitude\": $lon, \"date\": \"$date\", \"time\": \"$time\", \"utc_offset\": $utc}"
else
  IFS=, read -r az el extra <<< "$sun"
  [[ "$az" =~ ^$num$ && "${el:-}" =~ ^$num$ && -z "${extra:-}" ]] || die "--sun takes AZ,EL in degrees (got '$sun')"
  sun_json="{\"azimuth\": $az, \"elevation\": $el}"
fi

# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
# fresh OUT STAMP_TEXT IN...: OUT is newer than its inputs and was made by the same command.
fresh() {
  local target="$1" text="$2"; shift 2
  [[ "${FORCE:-0}" != 1 ]] && newer "$target" "$@" && [[ -f "$target.cmd" && "$(cat "$target.cmd")" == "$text" ]]
}
# Replaces FILE by the text on stdin only when it differs (a rewritten scene would look newer).
write_if_changed() {
  local file="$1" tmp; tmp="$(mktemp "$file.XXXXXX")"
  cat > "$tmp"
  if [[ -f "$file" ]] && cmp -s "$tmp" "$file"; then rm -f "$tmp"; else mv "$tmp" "$file"; fi
}

mkdir -p "$out"
name="$(basename "${dem%.*}")"
nyh="$out/$name.nyh"
inputs=("$dem")
for side in "${dem%.*}.prj" "$dem.aux.xml" "${dem%.*}.hdr"; do [[ -f "$side" ]] && inputs+=("$side"); done

# 1. DEM -> .nyh (with auto exaggeration: built at 1 first, to learn the relief).
build_nyh() {
  local k="$1"
  build=("$bin/nytr-heightmap" "$dem" -o "$nyh" --exaggeration "$k")
  if fresh "$nyh" "${build[*]}" "${inputs[@]}" "$bin/nytr-heightmap"; then
    echo "geodata: $nyh is up to date" >&2
  else
    echo "geodata: stage 1/3: the DEM into a heightmap" >&2
    run "${build[@]}"
    printf '%s' "${build[*]}" > "$nyh.cmd"
  fi
}
read_info() {
  info="$("$bin/nytr-info" "$nyh")"
  read -r W _ H _ <<< "$(field size)"
  read -r sx _ _ sy _ <<< "$(field spacing)"
  read -r hmin _ hmax _ <<< "$(field heights)"
}
field() { sed -n "s/^  $1: *//p" <<< "$info" | head -1; }
if [[ "$exaggeration" == auto ]]; then
  # Reuse a .nyh already built with the automatic value when the DEM has not changed.
  k=1
  [[ -f "$nyh.cmd" ]] && k="$(sed -nE 's/.*--exaggeration ([0-9.eE+-]+).*/\1/p' "$nyh.cmd")"
  build_nyh "${k:-1}"
  read_info
  exaggeration="$(awk -v W="$W" -v H="$H" -v sx="$sx" -v sy="$sy" -v lo="$hmin" -v hi="$hmax" \
    'BEGIN { d = sqrt(((W - 1) * sx) ^ 2 + ((H - 1) * sy) ^ 2); r = hi - lo; k = 1;
             if (r > 0 && r < d / 12) k = d / 12 / r; if (r <= 0) k = 1; if (k > 10) k = 10;
             printf "%.2g\n", k }')"
  if [[ "$exaggeration" != 1 ]]; then
    echo "geodata: low relief ($(awk -v lo="$hmin" -v hi="$hmax" 'BEGIN { print hi - lo }') m over the DEM): vertical exaggeration $exaggeration (--exaggeration 1 for none)" >&2
  fi
  build_nyh "$exaggeration"
else
  build_nyh "$exaggeration"
fi

# 2. Scenes, from what the heightmap says of itself.
echo "geodata: stage 2/3: the scene files" >&2
read_info
point=0; [[ "$(field 'samples are')" == points* ]] && point=1
geo=0; [[ "$(field CRS)" != none ]] && geo=1
# Map: the raster's footprint (half a sample further out for pixel-is-area data), north up, so the
# GeoTIFF lays over the DEM.
read -r cx cy fw fh zmax diag <<< "$(awk -v W="$W" -v H="$H" -v sx="$sx" -v sy="$sy" -v lo="$hmin" -v hi="$hmax" -v k="$exaggeration" -v p="$point" \
  'BEGIN { fw = (W - 1 + (p ? 0 : 1)) * sx; fh = (H - 1 + (p ? 0 : 1)) * sy; ex = (W - 1) * sx; ey = (H - 1) * sy;
           printf "%.9g %.9g %.9g %.9g %.9g %.9g\n", ex / 2, ey / 2, fw, fh, hi * k, sqrt(ex * ex + ey * ey) }')"
# Square pixels: the width covers the footprint exactly, the height to within half a pixel.
read -r map_h view_h <<< "$(awk -v w="$size" -v fw="$fw" -v fh="$fh" \
  'BEGIN { h = int(w * fh / fw + 0.5); if (h < 1) h = 1; printf "%d %.9g\n", h, fw * h / w }')"
# Water: heights at or below the sea level (object space: after exaggeration), when the DEM has any.
water=0
awk -v lo="$hmin" -v sea="$sea_level" 'BEGIN { exit !(lo <= sea) }' && water=1
read -r zsea zsea1 <<< "$(awk -v k="$exaggeration" -v sea="$sea_level" 'BEGIN { printf "%.9g %.9g\n", sea * k, (sea + 1) * k }')"
if [[ "$tint" == hypsometric ]]; then
  # Elevation (object space: after exaggeration) through the hypsometric ramp, over the DEM's range
  # above the sea.
  read -r zlo zhi <<< "$(awk -v lo="$hmin" -v hi="$hmax" -v k="$exaggeration" -v sea="$sea_level" -v w="$water" \
    'BEGIN { if (w && lo < sea) lo = sea; printf "%.9g %.9g\n", lo * k, (hi > lo ? hi : lo + 1) * k }')"
  land_node="\"land\": {\"type\": \"ramp\", \"input\": \"h\", \"min\": $zlo, \"max\": $zhi, \"preset\": \"hypsometric\"}, "
  land='"land"'
else
  land_node=""
  land='[0.42, 0.40, 0.34]'
fi
if [[ "$water" == 1 ]]; then
  echo "geodata: heights at or below $sea_level m are coloured as water (--sea-level)" >&2
  # wet: 1 at and below the sea level, 0 a metre above it; the ground colour blends land into water by it.
  nodes="$land_node\"wet\": {\"type\": \"ramp\", \"input\": \"h\", \"min\": $zsea, \"max\": $zsea1, \"stops\": [[0, [1, 1, 1]], [1, [0, 0, 0]]]}, \"wetness\": {\"type\": \"separate\", \"input\": \"wet\", \"channel\": \"r\"}, \"tint\": {\"type\": \"blend\", \"a\": $land, \"b\": [0.05, 0.16, 0.30], \"factor\": \"wetness\"}, \"g\": {\"type\": \"lambert\", \"color\": \"tint\"}"
elif [[ "$tint" == hypsometric ]]; then
  nodes="${land_node/\"land\"/\"tint\"}\"g\": {\"type\": \"lambert\", \"color\": \"tint\"}"
else
  nodes="\"g\": {\"type\": \"lambert\", \"color\": $land}"
fi
material="\"materials\": {\"ground\": {\"nodes\": {\"h\": {\"type\": \"elevation\"}, $nodes}, \"output\": \"g\"}}"
sky="{\"name\": \"sky\", \"type\": \"sky\", \"up\": [0, 0, 1], \"turbidity\": $turbidity, \"scale\": $exposure, \"ground_albedo\": 0.2, \"sun\": $sun_json}"
object="{\"name\": \"$name\", \"geometry\": \"$(basename "$nyh")\", \"material\": \"ground\"}"
write_if_changed "$out/$name-map.json" <<EOF2
{
  "camera": {"type": "orthographic", "position": [$cx, $cy, $(awk -v z="$zmax" -v d="$diag" 'BEGIN { print z + d }')], "look_at": [$cx, $cy, 0], "up": [0, 1, 0], "height": $view_h},
  "film": {"width": $size, "height": $map_h, "spp": $spp},
  "lights": [$sky],
  "objects": [$object],
  $material
}
EOF2
# Oblique: from the south-south-west (azimuth 200), 15 degrees down, 40 degree vertical field of
# view, 8:5: the camera backs off along its axis until all eight corners of the DEM's box (four
# corners at the lowest and the highest height) are inside the view, with a 4 % margin.
read -r ox oy oz lz <<< "$(awk -v cx="$cx" -v cy="$cy" -v ex="$(awk -v W="$W" -v sx="$sx" 'BEGIN { print (W - 1) * sx }')" \
  -v ey="$(awk -v H="$H" -v sy="$sy" 'BEGIN { print (H - 1) * sy }')" -v lo="$hmin" -v hi="$hmax" -v k="$exaggeration" \
  'BEGIN { pi = 3.14159265358979; a = 15 * pi / 180; b = 200 * pi / 180; mid = (lo + hi) / 2 * k;
           # f: viewing direction (from the camera to the centre); r: right; u: up.
           fx = -cos(a) * sin(b); fy = -cos(a) * cos(b); fz = -sin(a);
           rx = fy; ry = -fx; rn = sqrt(rx * rx + ry * ry); rx /= rn; ry /= rn; rz = 0;
           ux = ry * fz - rz * fy; uy = rz * fx - rx * fz; uz = rx * fy - ry * fx;
           tv = sin(20 * pi / 180) / cos(20 * pi / 180) * 0.96; th = tv * 8 / 5; d = 0;
           for (i = 0; i < 8; ++i) {
             px = (i % 2 ? ex : 0) - cx; py = (int(i / 2) % 2 ? ey : 0) - cy; pz = (i >= 4 ? hi : lo) * k - mid;
             z = px * fx + py * fy + pz * fz; x = px * rx + py * ry + pz * rz; y = px * ux + py * uy + pz * uz;
             need = (x < 0 ? -x : x) / th - z; if (need > d) d = need;
             need = (y < 0 ? -y : y) / tv - z; if (need > d) d = need;
           }
           printf "%.9g %.9g %.9g %.9g\n", cx - d * fx, cy - d * fy, mid - d * fz, mid }')"
write_if_changed "$out/$name-oblique.json" <<EOF2
{
  "camera": {"position": [$ox, $oy, $oz], "look_at": [$cx, $cy, $lz], "up": [0, 0, 1], "fov": 40},
  "film": {"width": $size, "height": $(( size * 5 / 8 )), "spp": $spp},
  "lights": [$sky],
  "objects": [$object],
  $material
}
EOF2

# 3. Renders: path B (nytr-render) of each view; path A (nytr-effect) of the map as a hillshade.
echo "geodata: stage 3/3: the renders" >&2
render() {  # render TOOL VIEW OUTPUT_SUFFIX [extra args]
  local tool="$1" v="$2" suffix="$3"; shift 3
  local exr="$out/$name-$suffix.exr"
  local cmd=("$bin/$tool" "$out/$name-$v.json" -o "$exr" "$@")
  if fresh "$exr" "${cmd[*]}" "$out/$name-$v.json" "$nyh" "$bin/$tool"; then
    echo "geodata: $exr is up to date" >&2
  else
    run "${cmd[@]}"
    printf '%s' "${cmd[*]}" > "$exr.cmd"
  fi
}
if [[ "$view" != oblique ]]; then
  if [[ "$geo" == 1 ]]; then
    render nytr-render map map --geotiff "$out/$name-map.tif"
  else
    echo "geodata: $dem has no CRS: the map view is written without a GeoTIFF" >&2
    render nytr-render map map
  fi
  # The effector's Whitted tracer on the same scene: the sun's direct light with hard shadows and
  # the sky as an ambient term, the classic hillshade look, in a fraction of the physical render.
  render nytr-effect map hillshade --spp 4
fi
[[ "$view" != map ]] && render nytr-render oblique oblique
echo "geodata: done, outputs in $out" >&2

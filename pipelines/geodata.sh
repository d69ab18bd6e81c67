#!/usr/bin/env bash
# Geodata, paths B and A — a DEM through nytr-heightmap into a .nyh, then nytr-render under a physical sky
# and sun: a top-down orthographic map view (EXR, PNG preview and a GeoTIFF with the DEM's
# georeference, to lay over the source in a GIS) and a perspective oblique view from the south.
#
#   pipelines/geodata.sh DEM [options]
#
#   -o, --out DIR         output directory (default: out/geodata)
#   --view map|oblique|both   which renders (default: both)
#   --size W              image width in pixels (default: 512; the map's height follows the DEM)
#   --spp N               samples per pixel (default: 64)
#   --exaggeration K      vertical exaggeration (default: 1)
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
# OUT/NAME-{map,oblique}.json. NYTR_BIN points at the tools (default: build/bin). A stage whose
# output is newer than its inputs (and was made by the same command) is skipped; FORCE=1 redoes
# everything. Every command is printed before it runs.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${NYTR_BIN:-$root/build/bin}"
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed -e '$d' -e 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "geodata: $*" >&2; exit 2; }

dem="" out="$root/out/geodata" view=both size=512 spp=64 exaggeration=1 sun="315,35" sun_at="" turbidity=3 exposure=0.02
tint=hypsometric
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) usage ;;
    -o|--out) out="${2:?}"; shift 2 ;;
    --view) view="${2:?}"; shift 2 ;;
    --size) size="${2:?}"; shift 2 ;;
    --spp) spp="${2:?}"; shift 2 ;;
    --exaggeration) exaggeration="${2:?}"; shift 2 ;;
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
[[ "$exaggeration" =~ ^$num$ && "$turbidity" =~ ^$num$ && "$exposure" =~ ^$num$ ]] || die "--exaggeration, --turbidity and --exposure take numbers"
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

# 1. DEM -> .nyh
build=("$bin/nytr-heightmap" "$dem" -o "$nyh" --exaggeration "$exaggeration" -q)
if fresh "$nyh" "${build[*]}" "${inputs[@]}" "$bin/nytr-heightmap"; then
  echo "geodata: $nyh is up to date" >&2
else
  run "${build[@]}"
  printf '%s' "${build[*]}" > "$nyh.cmd"
fi

# 2. Scenes, from what the heightmap says of itself.
info="$("$bin/nytr-info" "$nyh")"
field() { sed -n "s/^  $1: *//p" <<< "$info" | head -1; }
read -r W _ H _ <<< "$(field size)"
read -r sx _ _ sy _ <<< "$(field spacing)"
read -r hmin _ hmax _ <<< "$(field heights)"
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
if [[ "$tint" == hypsometric ]]; then
  # Elevation (object space: after exaggeration) through the hypsometric ramp, over the DEM's range.
  read -r zlo zhi <<< "$(awk -v lo="$hmin" -v hi="$hmax" -v k="$exaggeration" 'BEGIN { printf "%.9g %.9g\n", lo * k, (hi > lo ? hi : lo + 1) * k }')"
  material="\"materials\": {\"ground\": {\"nodes\": {\"h\": {\"type\": \"elevation\"}, \"tint\": {\"type\": \"ramp\", \"input\": \"h\", \"min\": $zlo, \"max\": $zhi, \"preset\": \"hypsometric\"}, \"g\": {\"type\": \"lambert\", \"color\": \"tint\"}}, \"output\": \"g\"}}"
else
  material='"materials": {"ground": {"nodes": {"g": {"type": "lambert", "color": [0.42, 0.40, 0.34]}}, "output": "g"}}'
fi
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
# Oblique: from the south-south-west, 15 degrees down, the whole DEM in a 40 degree view.
read -r ox oy oz lz <<< "$(awk -v cx="$cx" -v cy="$cy" -v d="$diag" -v lo="$hmin" -v hi="$hmax" -v k="$exaggeration" \
  'BEGIN { r = 0.9 * d; mid = (lo + hi) / 2 * k; a = 15 * 3.14159265358979 / 180; b = 200 * 3.14159265358979 / 180;
           printf "%.9g %.9g %.9g %.9g\n", cx + r * cos(a) * sin(b), cy + r * cos(a) * cos(b), mid + r * sin(a), mid }')"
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
render() {  # render TOOL VIEW OUTPUT_SUFFIX [extra args]
  local tool="$1" v="$2" suffix="$3"; shift 3
  local exr="$out/$name-$suffix.exr"
  local cmd=("$bin/$tool" "$out/$name-$v.json" -o "$exr" "$@" -q)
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

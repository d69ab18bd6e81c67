#!/usr/bin/env bash
# Every pipeline script as a new user meets it (issue 15): -h/--help prints the usage (arguments,
# environment, outputs) and exits 0; an unknown option is a usage error (exit 2) that writes
# nothing; a scene folder's PLY and glTF models are converted like OBJ ones; a model the scene names
# but the folder lacks, or one in a format nytr-mesh does not read, stops the run early naming the
# file (exit 3); a scene.json given instead of its folder is understood; a path that is neither is
# refused clearly; path-b.sh frames any model it is given (the Cornell camera is the Cornell box's).
set -euo pipefail
root="$1" bin="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export NYTR_BIN="$bin"
fail() { echo "FAIL: $*"; exit 1; }

# 1. --help and unknown options, for every script.
for s in path-a path-b path-c retune gallery contact-sheet geodata pt-vs-bdpt gi; do
  script="$root/pipelines/$s.sh"
  out="$("$script" --help)" || fail "$s.sh --help exited $?"
  grep -q "Usage: pipelines/$s.sh" <<< "$out" || fail "$s.sh --help prints no usage line"
  grep -q "NYTR_BIN" <<< "$out" || fail "$s.sh --help does not name NYTR_BIN"
  [[ "$("$script" -h)" == "$out" ]] || fail "$s.sh -h differs from --help"
  set +e
  (cd "$tmp" && "$script" --frobnicate "$tmp/new-out") > "$tmp/o" 2> "$tmp/e"
  code=$?
  set -e
  [[ $code == 2 ]] || { cat "$tmp/e"; fail "$s.sh --frobnicate exited $code, not 2"; }
  grep -q "unknown option '--frobnicate'" "$tmp/e" || { cat "$tmp/e"; fail "$s.sh does not name the unknown option"; }
  [[ ! -e "$tmp/new-out" && ! -e "$tmp/out" ]] || fail "$s.sh wrote output on a usage error"
done

# 2. A scene folder with PLY and glTF models (none of them OBJ).
scene="$tmp/duo"
mkdir -p "$scene"
cat > "$scene/tri.ply" <<'PLY'
ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
-1 -1 0
1 -1 0
0 1 0
3 0 1 2
PLY
cat > "$scene/quad.gltf" <<'GLTF'
{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
 "buffers": [{"byteLength": 60, "uri": "data:application/octet-stream;base64,AACAvwAAgL8AAAAAAACAPwAAgL8AAAAAAACAPwAAgD8AAAAAAACAvwAAgD8AAAAAAAABAAIAAAACAAMA"}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
               {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]}
GLTF
cat > "$scene/duo.json" <<'JSON'
{"camera": {"position": [0, 0, 6], "look_at": [0, 0, 0], "fov": 40},
 "film": {"width": 16, "height": 12, "spp": 1},
 "lights": [{"type": "environment", "radiance": 1}],
 "objects": [{"geometry": "tri.nyg"}, {"geometry": "quad.nyg", "transform": [{"translate": [0, 0, -1]}]}]}
JSON
"$root/pipelines/path-a.sh" "$scene" "$tmp/a" 16x12 1 2> "$tmp/log" || { cat "$tmp/log"; fail "path-a.sh on PLY + glTF"; }
for f in tri.nyg quad.nyg duo-a.exr; do [[ -s "$tmp/a/$f" ]] || { cat "$tmp/log"; fail "path-a.sh made no $f"; }; done
# The scene file instead of its folder.
"$root/pipelines/path-a.sh" "$scene/duo.json" "$tmp/a" 16x12 1 2> "$tmp/log" || { cat "$tmp/log"; fail "path-a.sh on duo.json"; }
grep -q "duo-a.exr is up to date" "$tmp/log" || { cat "$tmp/log"; fail "the scene file is not its folder's scene"; }

# 3. A model the scene names but the folder lacks (only a format nytr-mesh does not read).
echo "solid x" > "$scene/cone.stl"
python3 - "$scene/duo.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d["objects"].append({"geometry": "cone.nyg"}); json.dump(d, open(sys.argv[1], "w"))
PY
set +e
"$root/pipelines/path-c.sh" "$scene" "$tmp/c" 16x12 1 2> "$tmp/log"
code=$?
set -e
[[ $code == 3 ]] || { cat "$tmp/log"; fail "a missing model exited $code, not 3"; }
grep -q "/objects/2/geometry: no model for cone.nyg" "$tmp/log" || { cat "$tmp/log"; fail "the missing model is not named"; }
grep -q "cone.stl is not a format nytr-mesh reads" "$tmp/log" || { cat "$tmp/log"; fail "the STL is not named"; }
grep -q "nytr-render" "$tmp/log" && fail "path-c.sh rendered before failing"

# 4. Neither a folder nor a scene file.
set +e
"$root/pipelines/retune.sh" "$tmp/nothere" "$tmp/a" 2> "$tmp/log"
code=$?
set -e
[[ $code == 3 ]] || { cat "$tmp/log"; fail "retune.sh on a missing folder exited $code"; }
grep -q "nothere: not a scene folder nor a scene .json file" "$tmp/log" || { cat "$tmp/log"; fail "unclear message"; }
grep -q "cd:" "$tmp/log" && fail "a bash cd error leaked"

# 5. path-b.sh frames a model that is not the Cornell box, and lights it by default.
"$root/pipelines/path-b.sh" "$scene/tri.ply" "$tmp/b" 2 24x24 2> "$tmp/log" || { cat "$tmp/log"; fail "path-b.sh on tri.ply"; }
grep -q "camera-pos" "$tmp/b/tri.exr.cmd" && fail "path-b.sh kept a fixed camera for tri.ply"
grep -q "lit by a neutral default" "$tmp/log" || { cat "$tmp/log"; fail "no default light announced"; }
oiiotool "$tmp/b/tri.exr" --ch IndexOB.X -o "$tmp/ids.exr"
python3 - "$tmp/ids.exr" <<'PY' || fail "the triangle is not in the middle of path-b's image"
import subprocess, sys
# The centre pixel's object id is the triangle's (0), the corners see nothing (the background id,
# which OpenImageIO prints normalised, as 1).
out = subprocess.run(["oiiotool", "--dumpdata", sys.argv[1]], capture_output=True, text=True).stdout
vals = {}
for line in out.splitlines():
    line = line.strip()
    if line.startswith("Pixel ("):
        xy, v = line.split("):")
        x, y = map(int, xy[len("Pixel ("):].split(","))
        vals[(x, y)] = float(v.split()[0])
assert vals[(12, 12)] == 0, vals[(12, 12)]
assert vals[(0, 0)] != 0 and vals[(23, 23)] != 0, (vals[(0, 0)], vals[(23, 23)])
PY
# 3. pt-vs-bdpt.sh end to end, small: both renders, pt's spp from the pilot, the side-by-side PNG.
"$root/pipelines/pt-vs-bdpt.sh" "$tmp/pvb" 2 24x24 > "$tmp/o" 2> "$tmp/e" || { cat "$tmp/e"; fail "pt-vs-bdpt.sh failed"; }
grep -q "^pt-vs-bdpt: pt [0-9]* spp, cpu .* bdpt 2 spp" "$tmp/o" || { cat "$tmp/o"; fail "pt-vs-bdpt.sh printed no summary"; }
[[ "$(oiiotool --info "$tmp/pvb/pt-vs-bdpt.png")" == *"48 x   24"* ]] || fail "pt-vs-bdpt.png is not the two renders side by side"
set +e
"$root/pipelines/pt-vs-bdpt.sh" "$tmp/pvb2" 0 > /dev/null 2> "$tmp/e"
code=$?
set -e
[[ $code == 2 ]] || fail "pt-vs-bdpt.sh BDPT_SPP=0 exited $code, not 2"
echo "pipeline CLI ok"

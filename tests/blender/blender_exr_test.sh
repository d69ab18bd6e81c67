#!/usr/bin/env bash
# Every EXR nytr writes opens in Blender's compositor with every pass readable (issue 15): a
# physical frame with light groups and path C's light breakdown (nytr-render), path C's effected
# output (nytr-effect --physical) and path A's frame (nytr-effect). Each file is loaded into a
# compositor Image node by tests/blender/open_exr.py and every pass is composited to a file and its
# pixels read back: Blender must not crash, must drop no channel ("multilayer read: ..."), and must
# offer the passes nytr wrote (ids, Cryptomatte, fx.*, light groups). Skipped (exit 77) where Blender
# is not installed: scripts/setup.sh --with-blender installs it.
set -euo pipefail
root="$1" bin="$2"
command -v blender > /dev/null || { echo "SKIPPED: blender is not installed (scripts/setup.sh --with-blender)"; exit 77; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cat > "$tmp/quad.obj" <<'OBJ'
v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
f 4 3 2 1
OBJ
"$bin/nytr-mesh" -q "$tmp/quad.obj" -o "$tmp/quad.nyg"
cat > "$tmp/scene.json" <<'JSON'
{"camera": {"position": [0, 2, 3], "look_at": [0, 0, 0], "fov": 50},
 "film": {"width": 16, "height": 12, "spp": 4},
 "lights": [{"name": "key", "type": "point", "position": [0, 2, 1], "intensity": 4},
            {"name": "sky", "type": "environment", "radiance": 0.2}],
 "light_groups": {"key": ["key"], "fill": ["sky"]},
 "objects": [{"geometry": "quad.nyg", "material": "m"}],
 "materials": {"m": {"nodes": {"d": {"type": "lambert", "color": 0.6},
                               "t": {"type": "toon_ramp", "input": "d", "component": "diffuse", "bands": 3}},
                     "output": "t"}}}
JSON
"$bin/nytr-render" "$tmp/scene.json" --set film.effect_channels=true -q -o "$tmp/frame.exr"
"$bin/nytr-effect" "$tmp/scene.json" --physical "$tmp/frame.exr" -q -o "$tmp/effected.exr"
"$bin/nytr-effect" "$tmp/scene.json" -q -o "$tmp/path-a.exr"

check() {  # check FILE EXPECTED_PASS... : Blender reads FILE and offers each expected pass
  local file="$1"; shift
  mkdir -p "$tmp/passes"
  set +e
  timeout 600 blender -b --factory-startup --python "$root/tests/blender/open_exr.py" -- "$file" "$tmp/passes" fx light \
    > "$tmp/log" 2>&1
  local code=$?
  set -e
  [[ $code == 0 ]] || { tail -20 "$tmp/log"; fail "blender exited $code on $(basename "$file")"; }
  grep -q "^ok$" "$tmp/log" || { tail -20 "$tmp/log"; fail "blender did not read every pass of $(basename "$file")"; }
  ! grep -q "multilayer read:" "$tmp/log" || { grep "multilayer read:" "$tmp/log"; fail "blender dropped channels of $(basename "$file")"; }
  ! grep -q "channel with no rect" "$tmp/log" || fail "blender left channels of $(basename "$file") empty"
  for p in "$@"; do
    grep -qE "^pass $p [-0-9.e+]+$" "$tmp/log" || { grep "^pass\|^missing" "$tmp/log"; fail "no readable pass $p in $(basename "$file")"; }
  done
  ! grep -qE "^pass .* (nan|inf)" "$tmp/log" || fail "a pass of $(basename "$file") reads as NaN or inf"
  echo "blender reads $(basename "$file") ($(sed -n 's/^type //p' "$tmp/log")): $(grep -c '^pass ' "$tmp/log") passes"
  cp "$tmp/log" "$tmp/log-$(basename "$file")"
}
check "$tmp/frame.exr" -/Combined -/depth -/IndexOB -/IndexMA -/CryptoObject00 -/CryptoMaterial02 -/direct \
  fx/direct_diffuse fx/unshadowed fx/albedo light/key light/fill
grep -q "^type MULTILAYER$" "$tmp/log-frame.exr" || fail "the frame is not read as a multilayer EXR"
# Path C's output is R G B A alone: Blender reads it as a plain image (no layers to list).
check "$tmp/effected.exr" -/Image -/Alpha
check "$tmp/path-a.exr" -/Combined -/IndexOB -/N -/CryptoObject00 light/key
echo "blender exr ok"

#!/usr/bin/env bash
# The hostile-input suite (issue 16): every tool fed bad, careless and hostile inputs. Each case
# asserts the exact exit code, that stderr names the file and the place, that no output and no
# temporary (.nytr-*) is left, that every input is unchanged, and bounds on time (timeout) and
# memory (prlimit --as, skipped under AddressSanitizer, which reserves terabytes of address space).
#
#   tests/hostile/run.sh [BIN_DIR]      BIN_DIR defaults to $NYTR_HOSTILE_BUILD_DIR/bin, else build/bin
#   NYTR_HOSTILE_BUILD_DIR=build-asan tests/hostile/run.sh     the sanitizer build's tools
#   NYTR_HOSTILE_ONLY=regex             run only the cases whose name matches
#   NYTR_HOSTILE_SHARD=K/N              run only every N-th case, starting at the K-th (0 <= K < N):
#                                       the N shards together run every case once, in parallel
#                                       (each shard has its own scratch directory)
#
# Inputs are generated in a scratch directory by the tools themselves (nytr-mesh, nytr-render,
# nytr-heightmap) plus printf/python3; nothing is downloaded. Prints one line per case and a summary;
# exits 1 if any case failed.
set -u
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="${1:-${NYTR_HOSTILE_BUILD_DIR:-$root/build}/bin}"
bin="$(cd "$bin" && pwd)" || { echo "no tool directory $bin"; exit 2; }
for t in nytr-render nytr-effect nytr-mesh nytr-heightmap nytr-info nytr-idiff; do
  [[ -x "$bin/$t" ]] || { echo "missing $bin/$t"; exit 2; }
done
only="${NYTR_HOSTILE_ONLY:-}"
shard_k=0 shard_n=1
if [[ -n "${NYTR_HOSTILE_SHARD:-}" ]]; then
  if ! [[ "$NYTR_HOSTILE_SHARD" =~ ^([0-9]+)/([1-9][0-9]*)$ ]] || (( BASH_REMATCH[1] >= BASH_REMATCH[2] )); then
    echo "NYTR_HOSTILE_SHARD must be K/N with 0 <= K < N, not '$NYTR_HOSTILE_SHARD'"
    exit 2
  fi
  shard_k=${BASH_REMATCH[1]} shard_n=${BASH_REMATCH[2]}
fi
case_index=-1
# selected NAME: whether this run takes the case (NYTR_HOSTILE_ONLY, then the shard).
# A block of work that ends in its own check calls it first with that check's name; the check's
# second call is answered the same way without counting the case twice.
selected_name="" selected_answer=1
selected() {
  if [[ "$1" == "$selected_name" ]]; then return $selected_answer; fi
  selected_name="$1" selected_answer=1
  if [[ -n "$only" ]] && ! [[ "$1" =~ $only ]]; then return 1; fi
  case_index=$((case_index + 1))
  (( case_index % shard_n == shard_k )) && selected_answer=0
  return $selected_answer
}
sanitized=0
if nm -C "$bin/nytr-render" 2>/dev/null | grep -q "__asan_init"; then sanitized=1; fi
[[ -n "${NYTR_HOSTILE_SANITIZED:-}" ]] && sanitized=1
# Bounds: every case ends within `limit_s` seconds (sanitizers: 4x) and 2 GiB of address space.
limit_s=20
[[ $sanitized == 1 ]] && limit_s=80
mem_kib=$((2 * 1024 * 1024))

W="$(mktemp -d)"
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 2
mkdir in out
pass=0 fail=0 failed_names=()

# ---- inputs ----------------------------------------------------------------------------------------

build_inputs() {
  cat > in/quad.obj <<'EOF'
v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
EOF
  "$bin/nytr-mesh" -q in/quad.obj -o in/plane.nyg || return 1
  cat > in/scene.json <<'EOF'
{
  "camera": {"position": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
  "film": {"width": 8, "height": 8, "spp": 1},
  "lights": [{"name": "key", "type": "point", "position": [0, 1, 0], "intensity": 1}],
  "objects": [{"geometry": "plane.nyg", "name": "plane"}]
}
EOF
  # A small PNG (the preview of a render) and a texture scene using it.
  "$bin/nytr-render" -q in/scene.json -o in/tex.exr || return 1
  rm -f in/tex.exr
  head -c 120 in/tex.png > in/truncated.png
  texture_scene in/tex.png > in/textured.json
  # The path-C frame.
  "$bin/nytr-render" -q in/scene.json --set film.effect_channels=true -o in/frame.exr --no-preview || return 1
  # Scattered points and a height grid made from them.
  python3 - <<'EOF' > in/points.txt
for y in range(6):
    for x in range(6):
        print(x, y, (x * 7 + y * 3) % 5)
EOF
  "$bin/nytr-heightmap" -q --points in/points.txt --spacing 1 -o in/hill.nyh || return 1
  return 0
}

# A scene whose plane's colour is an image texture; $1 the texture path relative to in/.
texture_scene() {
  local tex="${1#in/}"
  cat <<EOF
{
  "camera": {"position": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
  "film": {"width": 8, "height": 8, "spp": 1},
  "lights": [{"name": "key", "type": "point", "position": [0, 1, 0], "intensity": 1}],
  "materials": {"m": {"nodes": {"t": {"type": "image_texture", "file": "$tex"},
                                "d": {"type": "lambert", "color": "t"}}, "output": "d"}},
  "objects": [{"geometry": "plane.nyg", "material": "m"}]
}
EOF
}

# ---- the check of one case -------------------------------------------------------------------------

# Every entry of in/ with its checksum (regular files) or its kind.
snapshot() { (cd in && find . -mindepth 1 | sort | while read -r f; do
  if [[ -L "$f" ]]; then echo "$f -> $(readlink "$f")"; elif [[ -f "$f" ]]; then echo "$f $(cksum < "$f")"; else echo "$f"; fi
done); }

fail_case() {
  echo "FAIL $name: $1"
  [[ -s err ]] && sed 's/^/    stderr: /' err | head -5
  fail=$((fail + 1))
  failed_names+=("$name")
  rm -rf out/* out/.[!.]* 2> /dev/null  # a failed case must not spoil the next one's check
  find "$W" -name '.nytr-*' -delete
}

# expect NAME CODE REGEX [--keep FILE] -- COMMAND...
#   Runs COMMAND (tool names resolve to $bin) bounded in time and memory, stdin from /dev/null;
#   checks the exit code, that stderr matches the extended REGEX (the file and the place), that
#   out/ is empty afterwards unless --keep names what a good run writes, that nothing new appears in
#   in/ and every file there is unchanged, and that no .nytr-* temporary is left anywhere.
expect() {
  name="$1" code="$2" pattern="$3"
  shift 3
  local keep=""
  if [[ "$1" == "--keep" ]]; then keep="$2"; shift 2; fi
  [[ "$1" == "--" ]] && shift
  selected "$name" || return 0
  local tool="$1"
  shift
  [[ -x "$bin/$tool" ]] && tool="$bin/$tool"
  local before
  before="$(snapshot)"
  local mem=()
  [[ $sanitized == 0 ]] && mem=(prlimit --as=$((mem_kib * 1024)))
  local t0=$SECONDS
  timeout -s KILL "$limit_s" "${mem[@]}" "$tool" "$@" < /dev/null > stdout 2> err
  local got=$?
  local took=$((SECONDS - t0))
  if [[ $got == 137 && $took -ge $limit_s ]]; then fail_case "did not finish within ${limit_s} s"; return; fi
  if [[ $got != "$code" ]]; then fail_case "exit code $got, expected $code"; return; fi
  if [[ -n "$pattern" ]] && ! grep -Eq -- "$pattern" err; then fail_case "stderr does not match /$pattern/"; return; fi
  if [[ $code != 0 ]] && grep -Eiq "libpng|TIFFRead|^ERROR 1:|AddressSanitizer|runtime error:" err; then
    fail_case "library noise or a sanitizer report on stderr"
    return
  fi
  local left
  left="$(cd out && find . -mindepth 1 | grep -v -x -F -- "./$keep" | sort | tr '\n' ' ')"
  if [[ -n "$left" ]]; then fail_case "left in out/: $left"; rm -rf out/* out/.[!.]*; return; fi
  rm -rf out/* out/.[!.]* 2>/dev/null
  if [[ "$(snapshot)" != "$before" ]]; then fail_case "the inputs changed"; return; fi
  local tmp
  tmp="$(find "$W" -name '.nytr-*' | head -3 | tr '\n' ' ')"
  if [[ -n "$tmp" ]]; then fail_case "temporaries left: $tmp"; find "$W" -name '.nytr-*' -delete; return; fi
  echo "ok   $name (exit $got, ${took} s)"
  pass=$((pass + 1))
}

# check NAME CONDITION-MESSAGE COMMAND...: a case that is a plain shell test.
check() {
  name="$1" message="$2"
  shift 2
  selected "$name" || return 0
  if "$@"; then
    echo "ok   $name"
    pass=$((pass + 1))
  else
    fail_case "$message"
  fi
}

# follow NAME MESSAGE COMMAND...: a check of what the case just before it left behind (its err, its
# output): it runs exactly when that case ran, so a shard never checks another case's stderr.
follow() {
  name="$1" message="$2"
  shift 2
  [[ $selected_answer == 0 ]] || return 0
  if "$@"; then
    echo "ok   $name"
    pass=$((pass + 1))
  else
    fail_case "$message"
  fi
}

build_inputs || { echo "cannot build the inputs"; exit 2; }
S=in/scene.json
source "$here/cases.sh"

shard_note=""
(( shard_n > 1 )) && shard_note=" (shard $shard_k/$shard_n)"
echo "hostile: $pass passed, $fail failed$shard_note"
if [[ $fail -gt 0 ]]; then
  printf '  failed: %s\n' "${failed_names[@]}"
  exit 1
fi
exit 0

# Shared by the pipeline scripts (source it): printing and up-to-date checks.
#
#   run CMD ARGS...   prints the command on stderr, then runs it
#   newer OUT IN...   true when OUT exists and is newer than every IN that exists

run() { printf '+ %s\n' "$*" >&2; "$@"; }

newer() {
  local target="$1"; shift
  [[ -e "$target" ]] || return 1
  for f in "$@"; do [[ -e "$f" && "$f" -nt "$target" ]] && return 1; done
  return 0
}

# stamped OUT CMD... : runs CMD unless OUT is newer than the files in the array `deps` and was made
# by the same command (kept in OUT.cmd); FORCE=1 always runs. `tag` names the script in messages.
stamped() {
  local target="$1"; shift
  if newer "$target" "${deps[@]}" && [[ -f "$target.cmd" && "$(cat "$target.cmd")" == "$*" && "${FORCE:-0}" != 1 ]]; then
    echo "$tag: $target is up to date (FORCE=1 redoes it)" >&2
  else
    run "$@"
    printf '%s' "$*" > "$target.cmd"
  fi
}

# scene_folder: makes $scene_dir and $out absolute (creating $out), and sets $name (the folder's
# name) and $scene (its <name>.json); exits 3 when the scene file is missing.
scene_folder() {
  scene_dir="$(cd "$scene_dir" && pwd)"
  name="$(basename "$scene_dir")"
  scene="$scene_dir/$name.json"
  [[ -f "$scene" ]] || { echo "$tag: no scene file $scene" >&2; exit 3; }
  mkdir -p "$out"
  out="$(cd "$out" && pwd)"
}

# scene_models SCENE_DIR OUT: every <model>.obj of a scene folder into OUT/<model>.nyg (skipped when
# up to date), and the array `sets` of --set options that point the scene's <model>.nyg objects at
# those files (scene files name their geometry beside themselves).
scene_models() {
  local dir="$1" dest="$2" model base nyg
  local -a inputs
  sets=()
  for model in "$dir"/*.obj; do
    base="$(basename "${model%.obj}")"
    nyg="$dest/$base.nyg"
    inputs=("$model")
    [[ -f "${model%.obj}.mtl" ]] && inputs+=("${model%.obj}.mtl")
    if newer "$nyg" "${inputs[@]}" "$bin/nytr-mesh" && [[ "${FORCE:-0}" != 1 ]]; then
      echo "$tag: $nyg is up to date" >&2
    else
      run "$bin/nytr-mesh" -q "$model" -o "$nyg"
    fi
  done
  while IFS= read -r line; do sets+=(--set "$line"); done < <(
    python3 - "$dir/$(basename "$dir").json" "$dest" <<'PY'
import json, os, sys
scene, out = sys.argv[1], sys.argv[2]
for i, o in enumerate(json.load(open(scene))["objects"]):
    g = o["geometry"]
    if g.endswith(".nyg") and not os.path.isabs(g):
        print("objects.%d.geometry=%s" % (i, json.dumps(os.path.join(out, os.path.basename(g)))))
PY
  )
}

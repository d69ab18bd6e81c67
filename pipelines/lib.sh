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

# usage: the running script's header comment (line 2 up to `set -euo pipefail`), as its --help.
usage() { sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; }

# positional MAX "$@": the script's positional arguments into the array `args` (at most MAX).
# -h/--help prints the usage on stdout and exits 0; an unknown option, or one argument too many,
# is a usage error (exit 2). `--` ends the options. Scripts with options of their own take them
# out before calling this.
positional() {
  local max="$1"; shift
  args=()
  while [[ $# -gt 0 ]]; do
    case "$1" in
      -h|--help) usage; exit 0 ;;
      --) shift; args+=("$@"); break ;;
      -?*) echo "$tag: unknown option '$1' (see $tag.sh --help)" >&2; exit 2 ;;
      *) args+=("$1"); shift ;;
    esac
  done
  if [[ ${#args[@]} -gt $max ]]; then
    echo "$tag: too many arguments: '${args[*]:$max}' (see $tag.sh --help)" >&2
    exit 2
  fi
}

# scene_folder: makes $scene_dir and $out absolute (creating $out), and sets $name (the folder's
# name) and $scene (its <name>.json). A scene file given instead of its folder is understood (its
# folder is then the scene folder and its name the scene's); anything else exits 3, naming it.
scene_folder() {
  if [[ -f "$scene_dir" && "$scene_dir" == *.json ]]; then
    scene="$(cd "$(dirname "$scene_dir")" && pwd)/$(basename "$scene_dir")"
    scene_dir="$(dirname "$scene")"
    name="$(basename "${scene%.json}")"
  elif [[ -d "$scene_dir" ]]; then
    scene_dir="$(cd "$scene_dir" && pwd)"
    name="$(basename "$scene_dir")"
    scene="$scene_dir/$name.json"
    [[ -f "$scene" ]] || { echo "$tag: no scene file $scene (a scene folder holds <folder name>.json)" >&2; exit 3; }
  else
    echo "$tag: $scene_dir: not a scene folder nor a scene .json file" >&2
    exit 3
  fi
  mkdir -p "$out"
  out="$(cd "$out" && pwd)"
}

# The model formats nytr-mesh reads.
model_formats=(obj ply gltf glb)

# mesh_inputs MODEL: the files a model's .nyg is made from, into the array `inputs` (an OBJ's MTL,
# a glTF's buffers and images in its folder are not listed: FORCE=1 redoes the conversion).
mesh_inputs() {
  inputs=("$1")
  [[ "$1" == *.obj && -f "${1%.*}.mtl" ]] && inputs+=("${1%.*}.mtl")
  return 0
}

# scene_models SCENE OUT: every <model>.nyg the scene file's objects name is made in OUT from the
# model beside the scene with that name and any format nytr-mesh reads (skipped when up to date),
# and the array `sets` gets the --set options that point the objects at those files. A .nyg that
# sits in the scene folder itself is used as it is. An object whose model is missing, or in a format
# nytr-mesh does not read, stops the run here (exit 3), naming the file.
#
# The plan (which model makes which .nyg, and the --set options) is kept in OUT/.<scene>.models and
# reused while it is newer than the scene file and its folder (a model added or removed changes the
# folder), so that a re-run (retune.sh) starts no interpreter: only the up-to-date checks are made.
scene_models() {
  local scene_file="$1" dest="$2" kind a b
  local plan_file
  plan_file="$dest/.$(basename "${scene_file%.json}").models"
  local -a plan=()
  sets=()
  if newer "$plan_file" "$scene_file" "$(dirname "$scene_file")" && [[ "${FORCE:-0}" != 1 ]]; then
    mapfile -t plan < "$plan_file"
  fi
  # The first line names the scene file the plan was made from (another scene of the same name may
  # have used OUT).
  if [[ ${#plan[@]} == 0 || "${plan[0]}" != "scene"$'\t'"$scene_file" ]]; then
    scene_plan "$scene_file" "$dest"
    plan=("scene"$'\t'"$scene_file" "${plan[@]}")
    # Kept only when it holds no error (an error is reported again on the next run).
    if [[ "${plan[*]}" != *error$'\t'* ]]; then
      printf '%s\n' "${plan[@]}" > "$plan_file.tmp" && mv "$plan_file.tmp" "$plan_file"
    fi
  fi
  for line in "${plan[@]}"; do
    IFS=$'\t' read -r kind a b <<< "$line"
    case "$kind" in
      error) echo "$tag: $a" >&2; exit 3 ;;
      mesh)
        mesh_inputs "$a"
        if newer "$b" "${inputs[@]}" "$bin/nytr-mesh" && [[ "${FORCE:-0}" != 1 ]]; then
          echo "$tag: $b is up to date" >&2
        else
          run "$bin/nytr-mesh" -q "$a" -o "$b"
        fi ;;
      set) sets+=(--set "$a") ;;
      scene) ;;
    esac
  done
}

# scene_plan SCENE OUT: scene_models' plan (lines "mesh SRC NYG", "set KEY=VALUE", "error TEXT",
# tab-separated) into the array `plan`, from the scene file.
scene_plan() {
  local scene_file="$1" dest="$2"
  mapfile -t plan < <(python3 - "$scene_file" "$dest" "${model_formats[@]}" <<'PY'
import json, os, sys
scene, out, formats = sys.argv[1], sys.argv[2], sys.argv[3:]
folder = os.path.dirname(scene)
try:
    doc = json.load(open(scene))
except (OSError, ValueError) as e:
    print("error\t%s: %s" % (scene, e)); sys.exit()
objects = doc.get("objects") if isinstance(doc, dict) else None
if not isinstance(objects, list):
    print("error\t%s: no \"objects\" array" % scene); sys.exit()
made = {}
for i, o in enumerate(objects):
    g = o.get("geometry") if isinstance(o, dict) else None
    if not isinstance(g, str) or os.path.isabs(g) or not g.endswith(".nyg"):
        continue  # heightmaps, absolute paths and mistakes are the renderer's to read or report
    base = os.path.join(folder, g[:-4])
    sources = [base + "." + f for f in formats if os.path.isfile(base + "." + f)]
    nyg = os.path.join(out, os.path.basename(g))
    if sources:
        if nyg not in made:
            made[nyg] = sources[0]
            print("mesh\t%s\t%s" % (sources[0], nyg))
    elif os.path.isfile(os.path.join(folder, g)):
        nyg = os.path.join(folder, g)
    else:
        others = sorted(f for f in os.listdir(os.path.dirname(base) or ".")
                        if os.path.splitext(f)[0] == os.path.basename(base))
        hint = (": %s is not a format nytr-mesh reads" % ", ".join(others)) if others else ""
        print("error\t%s:/objects/%d/geometry: no model for %s (looked for %s.{%s} beside the scene)%s"
              % (scene, i, g, base, ",".join(formats), hint))
        sys.exit()
    print("set\tobjects.%d.geometry=%s" % (i, json.dumps(nyg)))
PY
  )
}

#!/usr/bin/env bash
# Integrators with preparation passes on a loopback cluster of two polatsk-node processes
# (modules/integrators/integrator.h, "The preparation product"): sppm, photon_map shooting its
# photons with precomputed irradiance, and irrcache baking its cache (path and photon estimators)
# render the same pixels with --threads 1, --threads 2 and --cluster, the nodes run preparation
# tasks (their prepared state fetched as blobs), and nytr-render never falls back to this machine.
# Then photon_map and irrcache reading a .nyp that the scene names by a path relative to the tool's
# working directory: the nodes, run in another one, get the file as a blob.
# Usage: prepare_test.sh SOURCE_DIR BIN_DIR
set -euo pipefail
root="$1" bin="$2"
# shellcheck source=lib.sh
source "$root/tests/cluster/lib.sh"

base=$((23000 + ($$ % 200) * 10))  # 23000-24999
a=$((base + 1)) b=$((base + 2))
mkdir -p "$out/nodes" "$out/client"  # the nodes' working directory, and the tool's in the last cases
(cd "$out/nodes" && exec "$bin/polatsk-node" --listen "127.0.0.1:$a" --threads 1 > "$out/node-a.log" 2>&1) &
pids+=($!)
sleep 0.3
(cd "$out/nodes" && exec "$bin/polatsk-node" --listen "127.0.0.1:$b" --join "127.0.0.1:$a" --threads 1 \
  > "$out/node-b.log" 2>&1) &
pids+=($!)
for _ in $(seq 1 50); do
  n="$(timeout 10 "$bin/polatsk-node" --status "127.0.0.1:$a" 2>/dev/null | tail -n +2 | wc -l)"
  [[ "$n" -ge 2 ]] && break
  sleep 0.2
done
[[ "$n" -ge 2 ]] || fail "the nodes do not see each other"

"$bin/nytr-mesh" -q "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$out/cornell-box.nyg"
printf '%s' '{"camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
  "film": {"width": 48, "height": 48, "spp": 2}, "objects": [{"geometry": "cornell-box.nyg"}]}' > "$out/gi.json"

# case NAME INTEGRATOR_JSON: the render with 1 and 2 threads and through the cluster, bit for bit.
case_() {
  local name="$1" integ="$2"
  local args=("$out/gi.json" --set "integrator=$integ" --tile-size 16 --no-preview)
  timeout 300 "$bin/nytr-render" -q "${args[@]}" --threads 1 -o "$out/$name-t1.exr" || fail "$name --threads 1"
  timeout 300 "$bin/nytr-render" -q "${args[@]}" --threads 2 -o "$out/$name-t2.exr" || fail "$name --threads 2"
  timeout 300 "$bin/nytr-render" "${args[@]}" --threads 1 -o "$out/$name-cluster.exr" \
    --cluster "127.0.0.1:$a" -v 2> "$out/$name.log" || fail "$name through the cluster failed"
  grep -q "rendering on this machine only" "$out/$name.log" && fail "$name fell back to a local render"
  # A preparation batch (its per-node lines name the task) in which a node returned results.
  grep -Eq "tcp://127.0.0.1:[0-9]+: [1-9][0-9]* results.*per unit of render\.prepare" "$out/$name.log" ||
    fail "no $name preparation task ran on a node"
  for other in t2 cluster; do
    "$bin/nytr-idiff" "$out/$name-$other.exr" "$out/$name-t1.exr" --fail 0 > "$out/idiff.log" 2>&1 ||
      fail "$name: $other differs from --threads 1: $(cat "$out/idiff.log")"
  done
  echo "ok: $name is bit-identical with 1 and 2 threads and on the cluster"
}
case_ sppm '{"type": "sppm", "passes": 4, "photons_per_pass": 20000}'
case_ photon_map '{"type": "photon_map", "global_photons": 20000, "caustic_photons": 2000, "gather_rays": 4,
  "precomputed_irradiance": true}'
case_ irrcache '{"type": "irrcache", "indirect": {"type": "irradiance_cache", "accuracy": 0.5, "theta_samples": 4,
  "coarse_step_px": 16, "fine_step_px": 4}}'
case_ irrcache-photons '{"type": "irrcache", "indirect": {"type": "irradiance_cache", "accuracy": 0.5,
  "theta_samples": 4, "coarse_step_px": 16, "fine_step_px": 4, "estimator": "photons", "global_photons": 20000}}'

# file_case NAME INTEGRATOR_JSON: run in $out/client, where the scene names gi.nyp (and its geometry
# and a texture) by relative paths; the nodes' working directory has none of them. The render through
# the cluster is the local one bit for bit, and a node rendered tiles with the photons it got as a
# blob (checked against the key of the scene it rebuilt, whose files have other names there).
cp "$out/cornell-box.nyg" "$root/pipelines/scenes/gallery/textures/label.png" "$out/client/"
printf '%s' '{"camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
  "film": {"width": 48, "height": 48, "spp": 2}, "objects": [{"geometry": "cornell-box.nyg"}],
  "materials": {"red": {"nodes": {"t": {"type": "image_texture", "file": "label.png"},
                                  "d": {"type": "lambert", "color": "t"}}, "output": "d"}}}' > "$out/client/gi.json"
(cd "$out/client" && "$bin/nytr-photons" -q gi.json -o gi.nyp --photons 20000 --caustic-photons 2000) ||
  fail "nytr-photons"
[[ ! -e "$out/nodes/gi.nyp" ]] || fail "the nodes' directory holds gi.nyp"
file_case() {
  local name="$1" integ="$2"
  # 64 spp in 36 tiles: work left for the nodes once they have fetched the files and built the world.
  local args=(gi.json --set "integrator=$integ" --spp 64 --tile-size 8 --no-preview --threads 1)
  (cd "$out/client" && timeout 300 "$bin/nytr-render" -q "${args[@]}" -o "$name-t1.exr") || fail "$name locally"
  (cd "$out/client" && timeout 300 "$bin/nytr-render" "${args[@]}" -o "$name-cluster.exr" --cluster "127.0.0.1:$a" \
    -v 2> "$out/$name.log") || fail "$name through the cluster failed"
  grep -q "failed on tcp://" "$out/$name.log" && fail "$name: a task failed on a node: $(grep "failed on" "$out/$name.log")"
  grep -Eq "tcp://127.0.0.1:[0-9]+: [1-9][0-9]* results.*per unit of render\.tile" "$out/$name.log" ||
    fail "no $name tile ran on a node: $(grep -v 'rendering:' "$out/$name.log")"
  "$bin/nytr-idiff" "$out/client/$name-cluster.exr" "$out/client/$name-t1.exr" --fail 0 > "$out/idiff.log" 2>&1 ||
    fail "$name: the cluster render differs from the local one: $(cat "$out/idiff.log")"
  echo "ok: $name reads its photons file on the nodes, bit-identical"
}
file_case photon_map-file '{"type": "photon_map", "photons": "gi.nyp", "gather_rays": 4}'
file_case irrcache-file '{"type": "irrcache", "indirect": {"type": "irradiance_cache", "accuracy": 0.5,
  "theta_samples": 4, "coarse_step_px": 16, "fine_step_px": 4, "photons": "gi.nyp"}}'
echo "prepare cluster tests ok"

#!/usr/bin/env bash
# Global illumination, staged: the scene's geometry through nytr-mesh, its photon maps shot once by
# nytr-photons (.nyp), its irradiance cache baked once by nytr-irradiance (.nyi), then nytr-render
# twice: the photon_map integrator over the photons and the irrcache integrator over the cache, and
# nytr-effect --live (path C live) over the same cache.
#
# Usage: pipelines/gi.sh [-h|--help] [SCENE_DIR|SCENE.json] [OUT_DIR] [SIZE] [SPP]
#
# Defaults: pipelines/scenes/cornell-gi (the Cornell box) at 256x256, 16 spp into out/gi/:
# cornell-box.nyg, cornell-gi.nyp, cornell-gi.nyi, cornell-gi-photon_map.exr/.png,
# cornell-gi-irrcache.exr/.png and cornell-gi-live.exr/.png. A stage is skipped when its output is
# newer than its inputs and was made by the same command (FORCE=1 redoes every stage): render other
# sizes or sample counts from one photon map and one cache without shooting or baking again. Extra
# settings: PHOTON_ARGS (e.g. "--photons 500000"), BAKE_ARGS (e.g. "--accuracy 0.15"), RENDER_ARGS,
# EFFECT_ARGS (nytr-effect's, e.g. "--spp 8"); CACHE_ESTIMATOR=photons bakes the cache by final
# gathering over the photon map (nytr-irradiance --photons). NYTR_BIN points at the tools.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tag=gi
# shellcheck source=lib.sh
source "$root/pipelines/lib.sh"
positional 4 "$@"
scene_dir="${args[0]:-$root/pipelines/scenes/cornell-gi}"
out="${args[1]:-$root/out/gi}"
size="${args[2]:-256x256}"
spp="${args[3]:-16}"
bin="${NYTR_BIN:-$root/build/bin}"
scene_folder

# The Cornell scene borrows the Cornell box's OBJ.
models=("$scene_dir"/*.obj)
if [[ ! -e "${models[0]}" && "$name" == cornell-gi ]]; then
  src="$root/pipelines/scenes/cornell-box/cornell-box.obj"
  nyg="$out/cornell-box.nyg"
  if newer "$nyg" "$src" "${src%.obj}.mtl" "$bin/nytr-mesh" && [[ "${FORCE:-0}" != 1 ]]; then
    echo "$tag: $nyg is up to date" >&2
  else
    run "$bin/nytr-mesh" -q "$src" -o "$nyg"
  fi
  sets=(--set "objects.0.geometry=\"$nyg\"")
else
  scene_models "$scene" "$out"
fi

photons="$out/$name.nyp"
cache="$out/$name.nyi"
read -r -a photon_args <<< "${PHOTON_ARGS:-}"
read -r -a bake_args <<< "${BAKE_ARGS:-}"
read -r -a render_args <<< "${RENDER_ARGS:-}"
read -r -a effect_args <<< "${EFFECT_ARGS:-}"
deps=("$scene" "$bin/nytr-photons" "$out"/*.nyg)
stamped "$photons" "$bin/nytr-photons" "$scene" "${sets[@]}" "${photon_args[@]}" -o "$photons"
deps=("$scene" "$bin/nytr-irradiance" "$out"/*.nyg)
gather=()
if [[ "${CACHE_ESTIMATOR:-path}" == photons ]]; then  # final gathering over the photons just shot
  gather=(--photons "$photons")
  deps+=("$photons")
fi
stamped "$cache" "$bin/nytr-irradiance" "$scene" "${sets[@]}" --size "$size" "${gather[@]}" "${bake_args[@]}" -o "$cache"
deps=("$scene" "$bin/nytr-render" "$photons" "$out"/*.nyg)
stamped "$out/$name-photon_map.exr" "$bin/nytr-render" "$scene" "${sets[@]}" --set integrator.type=photon_map \
  --set "integrator.photons=\"$photons\"" --size "$size" --spp "$spp" \
  "${render_args[@]}" -o "$out/$name-photon_map.exr"
deps=("$scene" "$bin/nytr-render" "$cache" "$out"/*.nyg)
stamped "$out/$name-irrcache.exr" "$bin/nytr-render" "$scene" "${sets[@]}" --set integrator.type=irrcache \
  --set "integrator.indirect.file=\"$cache\"" --size "$size" --spp "$spp" "${render_args[@]}" \
  -o "$out/$name-irrcache.exr"
# Path C live over the same cache: nytr-effect renders the irrcache frame in-process with the light
# breakdown (film.effect_channels) and applies the scene's effect nodes to it (with none, as in
# cornell-gi, its image is the irrcache render's beauty).
deps=("$scene" "$bin/nytr-effect" "$cache" "$out"/*.nyg)
stamped "$out/$name-live.exr" "$bin/nytr-effect" "$scene" "${sets[@]}" --live --set integrator.type=irrcache \
  --set "integrator.indirect.file=\"$cache\"" --size "$size" --set "film.spp=$spp" "${effect_args[@]}" \
  -o "$out/$name-live.exr"
echo "$tag: wrote $photons, $cache, $out/$name-photon_map.exr, $out/$name-irrcache.exr and $out/$name-live.exr" \
  "(+ .png)" >&2

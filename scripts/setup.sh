#!/usr/bin/env bash
# Installs the Debian 12 packages nytr builds and tests with, if any are missing.
# As root it runs apt-get; otherwise it prints the exact command to run.
# Usage: scripts/setup.sh [--with-blender] [--with-examples] [--with-povray]
#   --with-blender   Blender: the comparison benchmark and the Blender compositor test of the EXRs
#   --with-examples  glmark2-data and npm: the third-party models and HDRIs of scripts/fetch-examples.sh
#   --with-povray    POV-Ray 3.7: the irradiance-cache comparison benchmark
set -euo pipefail
packages=(
  build-essential cmake ninja-build ccache pkg-config
  libembree-dev libopenexr-dev libimath-dev libopenimageio-dev openimageio-tools libpng-dev fonts-dejavu-core
  libcgal-dev libgmp-dev libmpfr-dev libglm-dev libtbb-dev
  nlohmann-json3-dev libcli11-dev libassimp-dev libxxhash-dev libgdal-dev gdal-bin
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev clang-format-14 python3
  libzmq3-dev cppzmq-dev libgrpc++-dev protobuf-compiler-grpc protobuf-compiler libprotobuf-dev slurm-wlm munge bc
)
for a in "$@"; do
  case "$a" in
    --with-blender) packages+=(blender) ;;
    --with-examples)
      packages+=(glmark2-data)
      # A machine with its own Node.js (not Debian's) already has npm, and Debian's npm conflicts with it.
      command -v npm >/dev/null || packages+=(npm)
      ;;
    --with-povray) packages+=(povray) ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then exit 0; fi
cmd=(apt-get install -y --no-install-recommends "${missing[@]}")
if [[ $(id -u) -ne 0 ]]; then
  echo "setup: missing Debian packages; run:" >&2
  echo "  sudo apt-get update && sudo ${cmd[*]}" >&2
  exit 1
fi
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
"${cmd[@]}"

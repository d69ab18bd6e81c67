#!/usr/bin/env bash
# The main job: installs missing Debian packages, builds nytr, renders the bundled Cornell box
# through the physical path (path B) into out/ (out/cornell-box.exr and out/cornell-box.png).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
"$root/pipelines/path-b.sh" "$@"

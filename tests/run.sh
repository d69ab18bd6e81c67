#!/usr/bin/env bash
# Builds nytr with its tests and runs the whole suite: every CTest test (unit, statistical,
# analytic-scene, reference-image and tool tests) plus short libFuzzer runs of every reader (tests/fuzz.sh).
#   tests/run.sh [ctest arguments...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh" -DNYTR_BUILD_TESTS=ON
build="${NYTR_BUILD_DIR:-$root/build}"
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure "$@"
"$root/tests/fuzz.sh"

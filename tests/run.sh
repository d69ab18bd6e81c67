#!/usr/bin/env bash
# CI: every check, in order of cost, each timed.
#   1. formatting (scripts/check_format.sh) and the layers of the include graph (scripts/check_layers.py)
#   2. the Release build with its tests: every CTest test (unit, statistical, analytic-scene,
#      reference-image and tool tests)
#   3. the checked build (tests/sanitize.sh): clang, -O1, ASan + UBSan, -Werror; the unit tests,
#      the hostile-input suite, and short libFuzzer runs of every reader from its corpus
# docs/CI.md says why the builds are made so.
#   tests/run.sh [ctest arguments for step 2...]
# NYTR_CI_SKIP_SANITIZE=1 skips step 3 and runs the fuzzers from their own build, build-fuzz/
# (tests/fuzz.sh), instead.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$SECONDS
stage() {
  local name="$1"
  shift
  local t=$SECONDS
  echo "ci: $name" >&2
  "$@"
  echo "ci: $name done in $((SECONDS - t)) s (total $((SECONDS - start)) s)" >&2
}
"$root/scripts/setup.sh"
stage "format check" "$root/scripts/check_format.sh"
stage "layer check" python3 "$root/scripts/check_layers.py"
build="${NYTR_BUILD_DIR:-$root/build}"
stage "release build" "$root/scripts/build.sh" -DNYTR_BUILD_TESTS=ON
stage "release tests" ctest --test-dir "$build" -j "$(nproc)" --output-on-failure "$@"
if [[ -z "${NYTR_CI_SKIP_SANITIZE:-}" ]]; then
  stage "checked build, unit tests, hostile input and fuzzing" "$root/tests/sanitize.sh"
else
  stage "fuzz" "$root/tests/fuzz.sh"
fi
echo "ci: all checks passed in $((SECONDS - start)) s" >&2

#!/usr/bin/env bash
# The checked build: clang, -O1, with AddressSanitizer and UndefinedBehaviorSanitizer (a finding aborts
# the test that trips it), NYTR_DCHECKs on, and warnings in nytr's own code as errors; in
# build-check/ (or $NYTR_CHECK_DIR). It builds the unit tests, the tools and the libFuzzer targets
# (not the integration tests under tests/, which the Release build runs), then runs, each timed:
#   1. the unit tests (ctest -L unit: the tests beside each module's, format's and tool's code);
#   2. the hostile-input suite (tests/hostile) against this build's tools;
#   3. short fuzz runs of every target from its committed corpus (tests/fuzz.sh with this build:
#      each committed input first, then new ones; NYTR_FUZZ_BUDGET seconds of CPU, 150 by default).
#   tests/sanitize.sh [ctest arguments...]
# -Werror is checked here rather than in the Release build: GCC 12's optimiser reports false
# -Wrestrict / -Wstringop-overflow warnings inside libstdc++ at -O3 with LTO (GCC bug 105329),
# which this build does not.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
check="${NYTR_CHECK_DIR:-$root/build-check}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [[ ! -f "$check/CMakeCache.txt" ]]; then
  # -O1: the unit tests' statistical checks take minutes at -O0 under the sanitizers. Clang with
  # line tables only (enough for the sanitizers' stack traces) compiles this build in about half
  # the time GCC takes with full debug information (film_exr.cpp: 11 s against 21 s), which keeps
  # CI inside its budget. The Release build is GCC's (with its warnings shown, not errors: see
  # the -Werror note above), so both compilers see every file.
  cmake -S "$root" -B "$check" "${generator[@]}" -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" \
    -DNYTR_SANITIZE=address,undefined -DNYTR_WERROR=ON -DNYTR_BUILD_TESTS=ON -DNYTR_BUILD_INTEGRATION_TESTS=OFF \
    -DNYTR_BUILD_FUZZERS=ON -DNYTR_BUILD_BENCHMARKS=OFF >/dev/null
fi
start=$SECONDS
step() { echo "sanitize: $1 done in $((SECONDS - t)) s (total $((SECONDS - start)) s)" >&2; t=$SECONDS; }
t=$SECONDS
cmake --build "$check" -j "$(nproc)"
step build
# Leaks are not findings here: the process-wide caches (TextureFiles::shared, OpenImageIO's own)
# live until exit by design.
# new_delete_type_mismatch=0: OpenImageIO 2.4's own TextureSystem::destroy frees its implementation
# object with the base class's size (ASan reports it inside libOpenImageIO, from any texture cache).
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:strict_string_checks=1:new_delete_type_mismatch=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$check" -L unit -j "$(nproc)" --output-on-failure "$@"
step "unit tests"

# The hostile-input suite (tests/hostile/README.md) against this build's tools: a sanitizer report
# fails its case (the suite allows 4x the time under a sanitizer and skips the memory cap).
# Three shards at once (most cases wait on a process, not on a core); each shard's log is printed
# whole after the run.
hostile_logs="$(mktemp -d)"
hostile_pids=()
for shard in 0 1 2; do
  NYTR_HOSTILE_SHARD="$shard/3" NYTR_HOSTILE_BUILD_DIR="$check" "$root/tests/hostile/run.sh" \
    > "$hostile_logs/$shard.log" 2>&1 &
  hostile_pids+=("$!")
done
hostile_failed=0
for i in 0 1 2; do wait "${hostile_pids[$i]}" || hostile_failed=1; done
cat "$hostile_logs"/*.log >&2
rm -rf "$hostile_logs"
if (( hostile_failed )); then
  echo "sanitize: the hostile-input suite failed under the sanitizers (the FAIL lines above)" >&2
  exit 1
fi
step "hostile-input suite"

# The fuzz targets, from this build. Leaks are findings here (libFuzzer checks each input), as
# they are in build-fuzz/: a fuzz target holds no process-wide cache.
ASAN_OPTIONS="strict_string_checks=1:new_delete_type_mismatch=0" NYTR_FUZZ_DIR="$check" \
  NYTR_FUZZ_JOBS="${NYTR_FUZZ_JOBS:-$(nproc)}" "$root/tests/fuzz.sh"
step fuzz

#!/usr/bin/env bash
# A short libFuzzer run of the .nyg reader (formats/geometry/nyg_fuzz.cpp), built with clang,
# AddressSanitizer and UBSan in build-fuzz/. Seeds: .nyg files made by nytr-mesh from the bundled
# scene. NYTR_FUZZ_SECONDS sets the run time (default 60). A crash fails the run (exit 1) and
# leaves the reproducer in build-fuzz/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${NYTR_BUILD_DIR:-$root/build}"
fuzz="$root/build-fuzz"
seconds="${NYTR_FUZZ_SECONDS:-60}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [[ ! -f "$fuzz/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$fuzz" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DNYTR_BUILD_FUZZERS=ON -DNYTR_CPU=portable -DNYTR_BUILD_TESTS=OFF -DNYTR_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$fuzz" --target nyg_fuzz -j "$(nproc)"
corpus="$fuzz/corpus"
mkdir -p "$corpus"
if [[ -z "$(ls -A "$corpus")" ]]; then
  "$build/bin/nytr-mesh" -q "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$corpus/cornell.nyg"
fi
cd "$fuzz"
echo "fuzz: nyg_fuzz for ${seconds}s" >&2
"$fuzz/bin/nyg_fuzz" -max_total_time="$seconds" -print_final_stats=1 "$corpus" 2> "$fuzz/fuzz.log" || {
  tail -n 40 "$fuzz/fuzz.log" >&2
  echo "fuzz: the .nyg reader crashed; see $fuzz/fuzz.log and the crash-* file in $fuzz" >&2
  exit 1
}
grep -E "stat::number_of_executed_units|Done" "$fuzz/fuzz.log" >&2 || true

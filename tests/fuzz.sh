#!/usr/bin/env bash
# Short libFuzzer runs of every fuzz target (tests/fuzz/README.md): builds build-fuzz/ with clang,
# AddressSanitizer and UBSan (NYTR_BUILD_FUZZERS=ON), then runs each bin/*_fuzz over its seed corpus
# tests/fuzz/corpus/<target>/ for a share of the time budget. A target is found by its name, so a
# new *_fuzz target (cmake/NytrFuzz.cmake) is run without changing this script.
#
# Environment:
#   NYTR_FUZZ_SECONDS   seconds per target (default: NYTR_FUZZ_BUDGET / number of targets, at least 5)
#   NYTR_FUZZ_BUDGET    total seconds when NYTR_FUZZ_SECONDS is unset (default 150: CI's share)
#   NYTR_FUZZ_TARGETS   space-separated target names to run (default: all)
#   NYTR_FUZZ_JOBS      targets run at once (default: the cores, nproc)
#   NYTR_FUZZ_DIR       build folder (default build-fuzz; tests/sanitize.sh passes the checked build's)
#   NYTR_FUZZ_SUMMARY   file that receives the summary table too
# Exit 1 when any target crashed, leaked, hung (-timeout) or ran out of memory (-rss_limit_mb); the
# reproducer is build-fuzz/findings/<target>-crash-* (rerun: build-fuzz/bin/<target> FILE).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Absolute: the runs below change directory, and a relative NYTR_FUZZ_DIR is the caller's.
fuzz="$(realpath -m "${NYTR_FUZZ_DIR:-$root/build-fuzz}")"
jobs="${NYTR_FUZZ_JOBS:-$(nproc)}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [[ ! -f "$fuzz/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$fuzz" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DNYTR_BUILD_FUZZERS=ON -DNYTR_CPU=portable -DNYTR_BUILD_TESTS=OFF -DNYTR_BUILD_BENCHMARKS=OFF >/dev/null
fi
# nytr_fuzzers (cmake/NytrFuzz.cmake) and any other target named *_fuzz.
mapfile -t extra < <(cmake --build "$fuzz" --target help 2>/dev/null | grep -oE '^[A-Za-z0-9_]+_fuzz(:|$)' | tr -d ':' |
  sort -u)
cmake --build "$fuzz" --target nytr_fuzzers "${extra[@]}" -j "$(nproc)"

targets=()
if [[ -n "${NYTR_FUZZ_TARGETS:-}" ]]; then
  read -r -a targets <<< "$NYTR_FUZZ_TARGETS"
else
  for f in "$fuzz"/bin/*_fuzz; do [[ -x "$f" ]] && targets+=("$(basename "$f")"); done
fi
(( ${#targets[@]} > 0 )) || { echo "fuzz: no *_fuzz targets in $fuzz/bin" >&2; exit 1; }
seconds="${NYTR_FUZZ_SECONDS:-$(( ${NYTR_FUZZ_BUDGET:-150} / ${#targets[@]} ))}"
(( seconds >= 5 )) || seconds=5

mkdir -p "$fuzz/findings" "$fuzz/logs"
# Seeds: tests/fuzz/corpus/<target>/.
seeds_of() {
  if [[ -d "$root/tests/fuzz/corpus/$1" ]]; then echo "$root/tests/fuzz/corpus/$1"; fi
}
run_one() {
  local t="$1" seeds work="$fuzz/corpus/$1"
  seeds="$(seeds_of "$t")"
  mkdir -p "$work"
  [[ -n "$seeds" ]] || { echo "fuzz: $t has no seed corpus (tests/fuzz/corpus/$t)" >&2; return 1; }
  # New inputs go to the first folder (the build's), never into the committed seeds.
  ( cd "$fuzz/findings" && "$fuzz/bin/$t" -max_total_time="$seconds" -print_final_stats=1 -timeout=20 \
      -rss_limit_mb=2560 -artifact_prefix="$fuzz/findings/$t-" "$work" "$seeds" ) \
    > "$fuzz/logs/$t.log" 2>&1
}

echo "fuzz: ${#targets[@]} targets, ${seconds}s each, $jobs at once" >&2
declare -A status
pending=("${targets[@]}")
running=()
while (( ${#pending[@]} > 0 || ${#running[@]} > 0 )); do
  while (( ${#pending[@]} > 0 && ${#running[@]} < jobs )); do
    t="${pending[0]}"
    pending=("${pending[@]:1}")
    run_one "$t" &
    running+=("$!:$t")
  done
  still=()
  for entry in "${running[@]}"; do
    pid="${entry%%:*}" t="${entry#*:}"
    if kill -0 "$pid" 2>/dev/null; then
      still+=("$entry")
    else
      if wait "$pid"; then status[$t]=ok; else status[$t]=FAILED; fi
    fi
  done
  running=("${still[@]+"${still[@]}"}")
  (( ${#running[@]} == 0 )) || sleep 1
done

failed=0
summary="$(printf '%-12s %8s %12s %8s %s\n' target seconds executions corpus result)"
for t in "${targets[@]}"; do
  log="$fuzz/logs/$t.log"
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)"
  [[ -n "$execs" ]] || execs="$(grep -oE '^#[0-9]+' "$log" | tail -n 1 | tr -d '#' || true)"
  corpus="$(ls "$fuzz/corpus/$t" | wc -l)"
  result="${status[$t]}"
  if [[ "$result" != ok ]]; then
    failed=1
    result="FAILED: $(grep -m1 -E 'ERROR: (libFuzzer|AddressSanitizer|UndefinedBehaviorSanitizer|LeakSanitizer)|runtime error|==ERROR|deadly signal|timeout|out-of-memory' "$log" || echo "see $log")"
  fi
  summary+=$'\n'"$(printf '%-12s %8s %12s %8s %s' "$t" "$seconds" "${execs:-?}" "$corpus" "$result")"
done
echo "$summary" >&2
[[ -z "${NYTR_FUZZ_SUMMARY:-}" ]] || echo "$summary" > "$NYTR_FUZZ_SUMMARY"
if (( failed )); then
  # CI keeps only this output: each failure's report and a small reproducer go into it.
  for t in "${targets[@]}"; do
    [[ "${status[$t]}" == ok ]] && continue
    echo "fuzz: $t report:" >&2
    sed -n '/ERROR: \|deadly signal\|runtime error/,$p' "$fuzz/logs/$t.log" | grep -v '^"' | head -n 60 >&2
    for f in "$fuzz/findings/$t"-*; do
      [[ -f "$f" ]] || continue
      if (( $(stat -c %s "$f") <= 8192 )); then
        echo "fuzz: reproducer $(basename "$f") (base64; decode and run $fuzz/bin/$t FILE):" >&2
        base64 -w 120 "$f" >&2
      fi
    done
  done
  echo "fuzz: findings in $fuzz/findings (logs in $fuzz/logs)" >&2
  exit 1
fi

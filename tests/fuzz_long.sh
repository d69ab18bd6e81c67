#!/usr/bin/env bash
# The long fuzz run (tests/fuzz/README.md): every *_fuzz target for 10 minutes (NYTR_FUZZ_SECONDS
# overrides), the table of executions and results in build-fuzz/fuzz_long.txt. CPU heavy: it uses
# NYTR_FUZZ_JOBS cores (default 1). Exit 1 on any finding, as tests/fuzz.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export NYTR_FUZZ_SECONDS="${NYTR_FUZZ_SECONDS:-600}"
export NYTR_FUZZ_SUMMARY="${NYTR_FUZZ_SUMMARY:-${NYTR_FUZZ_DIR:-$root/build-fuzz}/fuzz_long.txt}"
exec "$root/tests/fuzz.sh"

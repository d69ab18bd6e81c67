#!/usr/bin/env bash
#SBATCH --job-name=nytr-render
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
# A render on a Slurm allocation: one polatsk-node per Slurm task (started with srun), all joining the
# first one, then nytr-render against them; the batch script's own process works too.
#
#   sbatch --ntasks=16 pipelines/slurm/render.sbatch scene.json out.exr [nytr-render options...]
#
# NYTR_BIN: directory of the tools (default: build/bin next to this script's repository).
# POLATSK_PORT: first port (default 7000 + job id % 1000; each task on a host takes the next one).
# POLATSK_KEYS: an existing key directory (polatsk-node --make-keys); default: new keys for this job
#   in the submit directory (it must be on a file system every node sees), removed at the end.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch [--ntasks=N] render.sbatch SCENE OUTPUT.exr [nytr-render options...]" >&2
  exit 2
fi
scene="$1" output="$2"
shift 2
: "${SLURM_JOB_ID:?render.sbatch runs inside a Slurm allocation (sbatch or salloc)}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ -n "${SLURM_SUBMIT_DIR:-}" && ! -f "$here/../../CMakeLists.txt" ]]; then here="$SLURM_SUBMIT_DIR/pipelines/slurm"; fi
bin="${NYTR_BIN:-$here/../../build/bin}"
port="${POLATSK_PORT:-$((7000 + SLURM_JOB_ID % 1000))}"
ntasks="${SLURM_NTASKS:-1}"
first_host="$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)"
# ZeroMQ binds addresses, not host names: use the first address each host resolves to.
first="$(getent hosts "$first_host" | awk '{print $1; exit}')"
first="${first:-$first_host}"
keys="${POLATSK_KEYS:-}"
made_keys=""
if [[ -z "$keys" ]]; then
  keys="${SLURM_SUBMIT_DIR:-$PWD}/.polatsk-keys-$SLURM_JOB_ID"
  "$bin/polatsk-node" --make-keys "$keys" > /dev/null
  made_keys="$keys"
fi
cleanup() {
  if [[ -n "${step:-}" ]] && kill -0 "$step" 2>/dev/null; then
    # SIGTERM to the nodes themselves (they stop cleanly, exit 0); srun then ends on its own.
    scancel --signal=TERM "$SLURM_JOB_ID.0" 2>/dev/null || kill "$step" 2>/dev/null
    for _ in $(seq 1 50); do kill -0 "$step" 2>/dev/null || break; sleep 0.2; done
    kill "$step" 2>/dev/null
    wait "$step" 2>/dev/null
  fi
  [[ -n "$made_keys" ]] && rm -rf "$made_keys"
  true
}
trap cleanup EXIT

# Task 0 on the first host is the join address; every other task listens on port + its local id.
# shellcheck disable=SC2016
srun --ntasks="$ntasks" --kill-on-bad-exit=0 bash -c '
  p=$(('"$port"' + SLURM_LOCALID)); join=()
  [[ "$SLURM_PROCID" != 0 ]] && join=(--join "'"$first"':'"$port"'")
  me=$(getent hosts "$(hostname)" | awk "{print \$1; exit}"); me=${me:-$(hostname)}
  exec "'"$bin"'/polatsk-node" --listen "$me:$p" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --keys "'"$keys"'" "${join[@]}"' &
step=$!

# Wait (at most 60 s, less if the step dies) until the first node sees every member.
n=0
deadline=$((SECONDS + 60))
while ((SECONDS < deadline)) && kill -0 "$step" 2>/dev/null; do
  n=$("$bin/polatsk-node" --status "$first:$port" --keys "$keys" 2>/dev/null | tail -n +2 | wc -l || true)
  [[ "$n" -ge "$ntasks" ]] && break
  sleep 0.2
done
if ! kill -0 "$step" 2>/dev/null; then
  echo "render.sbatch: the srun step of polatsk-node ended early" >&2
  exit 1
fi
echo "render.sbatch: ${n:-0} of $ntasks nodes up at $first:$port" >&2
"$bin/polatsk-node" --status "$first:$port" --keys "$keys" >&2 || true

"$bin/nytr-render" "$scene" -o "$output" --cluster "$first:$port" --cluster-keys "$keys" "$@"

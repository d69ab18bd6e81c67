# Shared by the loopback cluster test scripts (source it after setting root and bin): a scratch
# folder $out for logs and outputs, the array pids of background processes (nodes) to stop on exit
# (stopped ones are continued first, so that they can die), and fail MESSAGE, which prints the
# message and the tail of every log in $out, then exits 1.
out="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -CONT "$p" 2>/dev/null || true; kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$out"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$out"/*.log; do echo "== $f" >&2; tail -n 30 "$f" >&2; done
  exit 1
}

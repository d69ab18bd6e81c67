#!/usr/bin/env bash
# pipelines/slurm/render.sbatch for real: a one-machine Slurm (munged + slurmctld + slurmd, started
# and stopped here, all state in a temporary directory), a job of two Slurm tasks, and the render
# compared pixel for pixel with a local one. Skips (exit 77) with the reason where the machine has
# no Slurm or munge, or they cannot start. Usage: slurm_test.sh SOURCE_DIR BIN_DIR
set -uo pipefail
root="$1" bin="$2"
skip() { echo "skip: slurm test: $*"; exit 77; }
fail() {
  echo "FAIL: slurm test: $*" >&2
  for f in "$dir"/*.log "$dir"/slurm-*.out; do [[ -f "$f" ]] && { echo "== $f" >&2; tail -n 20 "$f" >&2; }; done
  exit 1
}
for exe in munged mungekey slurmctld slurmd sbatch sinfo scontrol srun; do
  command -v "$exe" > /dev/null || skip "$exe not found (Debian packages slurm-wlm and munge)"
done
[[ $(id -u) -eq 0 ]] || skip "starting slurmd needs root"
dir="$(mktemp -d /tmp/nytr-slurm.XXXXXX)"
chmod 755 "$dir"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
host="$(hostname -s)"
ports=$((25000 + ($$ % 70) * 100))  # 25000-31999

mungekey -c -k "$dir/munge.key" > /dev/null 2>&1 || skip "mungekey cannot make a key"
chmod 600 "$dir/munge.key"
munged -F --force --key-file="$dir/munge.key" --socket="$dir/munge.sock" --pid-file="$dir/munged.pid" \
  --log-file="$dir/munged.log" --seed-file="$dir/munge.seed" > /dev/null 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do [[ -S "$dir/munge.sock" ]] && break; sleep 0.1; done
[[ -S "$dir/munge.sock" ]] || skip "munged did not start: $(tail -n 3 "$dir/munged.log" 2>/dev/null)"

mkdir -p "$dir/state" "$dir/spool"
cpus=$(nproc)
cat > "$dir/slurm.conf" << EOF
ClusterName=nytrtest
SlurmctldHost=$host
SlurmctldPort=$ports
SlurmdPort=$((ports + 1))
SrunPortRange=$((ports + 2))-$((ports + 61))
AuthType=auth/munge
AuthInfo=socket=$dir/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
EOF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" > "$dir/slurmctld.stdout.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$dir/slurmd.stdout.log" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 1 100); do
  if sinfo -h -o %T 2> /dev/null | grep -Eq "idle|mixed"; then up=1; break; fi
  sleep 0.2
done
[[ $up -eq 1 ]] || skip "slurmctld/slurmd did not come up: $(tail -n 3 "$dir/slurmctld.log" "$dir/slurmd.log" 2>/dev/null | tr '\n' ' ')"
echo "slurm test: one-machine Slurm up on $host"

"$bin/nytr-mesh" "$root/pipelines/scenes/cornell-box/cornell-box.obj" -o "$dir/cornell.nyg" -q || fail "nytr-mesh"
cam=(--camera-pos 278,273,-800 --camera-look 278,273,0 --camera-up 0,1,0 --fov 39.3077 --size 48x36 --spp 4
  --tile-size 16 --threads 1)
timeout 120 "$bin/nytr-render" "$dir/cornell.nyg" "${cam[@]}" -o "$dir/local.exr" -q || fail "local render"
cd "$dir" || fail "cd"
NYTR_BIN="$bin" timeout 240 sbatch --wait --ntasks=2 --cpus-per-task=1 --output="$dir/slurm-%j.out" \
  "$root/pipelines/slurm/render.sbatch" "$dir/cornell.nyg" "$dir/slurm.exr" "${cam[@]}" -v > "$dir/sbatch.log" 2>&1 ||
  fail "the job failed"
grep -q "2 of 2 nodes up" "$dir"/slurm-*.out || fail "the job's nodes did not all come up"
"$bin/nytr-idiff" "$dir/slurm.exr" "$dir/local.exr" --fail 0 > "$dir/idiff.log" 2>&1 ||
  fail "the Slurm render differs from the local one: $(cat "$dir/idiff.log")"
echo "slurm test ok: render.sbatch on 2 Slurm tasks is bit-identical to the local render"

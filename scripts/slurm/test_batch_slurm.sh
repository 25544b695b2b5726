#!/usr/bin/env bash
# Runs a 3-job manifest as a Slurm array on a throwaway single-node Slurm and
# checks it gives what one `batch` call without Slurm gives; then cancels a
# running task (scancel) and checks that resubmitting it resumes the job from
# its checkpoint to the uninterrupted result.
#
#   scripts/slurm/test_batch_slurm.sh path/to/textr3mesh-cli
#
# Starts munged, slurmctld and slurmd for localhost (own key, socket, ports,
# state and logs in a temporary folder; nothing of the system's own setup is
# used), submits `sbatch --array=0-2 --wait`, compares, cancels and resubmits
# the long job, compares, and stops every daemon
# it started on exit, whatever happens (every wait is bounded: about 6 min at
# most). Exit 77 (CTest's skip code) when slurmctld, slurmd, slurm-client or
# munge is not installed or it does not run as root (slurmd starts job steps
# as the submitting user).
set -euo pipefail

cli=$(realpath "${1:?usage: test_batch_slurm.sh TEXTR3MESH_CLI}")
here=$(cd "$(dirname "$0")" && pwd)
assets="$here/../../assets/meshes"
for tool in munged slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not installed (scripts/install-deps.sh)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root (slurmd)"; exit 77; }
# Inside an outer Slurm job its variables would steer sbatch and the CLI.
while read -r var; do unset "$var"; done < <(compgen -e | grep -E '^(SLURM|SBATCH|SALLOC)_' || true)

tmp=$(mktemp -d /tmp/r3m-slurm-XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
  local status=$?
  # Jobs first (slurmstepd outlives slurmd), then the daemons, last started first.
  [ -n "${SLURM_CONF:-}" ] && timeout 10 scancel --user="$(id -un)" 2>/dev/null && sleep 1
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    for log in "$tmp"/*.log "$tmp"/task-*.out; do [ -f "$log" ] && { echo "== $log"; tail -n 20 "$log"; }; done
  fi
  rm -rf "$tmp"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# munge: its own key and socket.
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
munged --force --key-file="$tmp/munge.key" --socket="$tmp/munge.sock" --pid-file="$tmp/munged.pid" \
  --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" --foreground 2>/dev/null &
pids+=($!)

host=$(hostname -s)
port=$((20000 + RANDOM % 20000))
mkdir -p "$tmp/state" "$tmp/spool"
cat >"$tmp/slurm.conf" <<CONF
ClusterName=r3mtest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$tmp/munge.sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
for _ in $(seq 50); do [ -S "$tmp/munge.sock" ] && break; sleep 0.1; done
# -D: in the foreground (their pids are ours to stop); they log to the files of slurm.conf.
slurmctld -D -i >"$tmp/slurmctld.stderr.log" 2>&1 &
pids+=($!)
slurmd -D >"$tmp/slurmd.stderr.log" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
  sleep 0.5
done
[ "$(sinfo -h -o %T 2>/dev/null)" = idle ] || { echo "FAIL: the node did not come up"; exit 1; }

# The three small target-guided jobs of CliBatch.WholeAndPerIndexRunsGiveTheSameOutputsAndRerunsSkip.
small="--render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16 --render-every 0 --checkpoint-every 0"
cat >"$tmp/jobs.jsonl" <<JOBS
{"name": "sphere-to-cube", "mesh": "$assets/icosphere3.obj", "target": "$assets/cube.obj", "config": {"iterations": 3, "seed": 1}}
{"name": "cube-to-cylinder", "mesh": "$assets/cube.obj", "target": "$assets/cylinder.obj", "config": {"iterations": 2, "nsf": {"width": 16}}}
{"mesh": "$assets/icosphere3.obj", "target": "$assets/cylinder.obj", "config": {"iterations": 2, "seed": 7}}
JOBS
# shellcheck disable=SC2086  # $small: several options
TEXTR3MESH_CLI="$cli" timeout 90 sbatch --wait --array=0-2 --cpus-per-task=1 --mem=0 --time=5 \
  --output="$tmp/task-%a.out" --chdir="$tmp" "$here/batch.sbatch" "$tmp/jobs.jsonl" "$tmp/slurm" $small
# shellcheck disable=SC2086
timeout 30 env -u SLURM_ARRAY_TASK_ID "$cli" --threads 1 batch "$tmp/jobs.jsonl" --out "$tmp/local" $small 2>/dev/null

for job in sphere-to-cube cube-to-cylinder job-2; do
  for file in mesh.obj mesh.ply base.obj renders/final.png result.json; do
    cmp -s "$tmp/slurm/runs/$job/$file" "$tmp/local/runs/$job/$file" || { echo "FAIL: $job/$file differs"; exit 1; }
  done
done
for task in 0 1 2; do  # one job per task: task K ran job K (the CLI's stderr is in the task's output)
  if [ "$(grep -c ': done, ' "$tmp/task-$task.out")" -ne 1 ] || ! grep -q "^job $task .*: done, " "$tmp/task-$task.out"; then
    echo "FAIL: task $task did not run job $task alone"; cat "$tmp/task-$task.out"; exit 1
  fi
done
grep -q '"done": 3' "$tmp/slurm/summary.json" || { echo "FAIL: the summary lacks a job"; cat "$tmp/slurm/summary.json"; exit 1; }

# A task cancelled mid-run (scancel: SIGTERM first, as at the time limit)
# checkpoints; the same submission again resumes it to the uninterrupted result.
cat >"$tmp/long.jsonl" <<JOBS
{"name": "long", "mesh": "$assets/icosphere3.obj", "target": "$assets/cube.obj", "config": {"iterations": 80, "checkpoint_every": 2}}
JOBS
submit_long() {  # sbatch options...
  # shellcheck disable=SC2086
  TEXTR3MESH_CLI="$cli" timeout 90 sbatch --parsable "$@" --array=0 --cpus-per-task=1 --mem=0 --time=5 --chdir="$tmp" \
    "$here/batch.sbatch" "$tmp/long.jsonl" "$tmp/slurm-long" $small
}
id=$(submit_long --output="$tmp/long-1.out")
for _ in $(seq 300); do [ -f "$tmp/slurm-long/runs/long/checkpoint.pt" ] && break; sleep 0.1; done
scancel "$id"
for _ in $(seq 300); do [ -z "$(squeue -h -j "$id" 2>/dev/null)" ] && break; sleep 0.1; done
[ ! -f "$tmp/slurm-long/runs/long/result.json" ] || { echo "FAIL: the job ended before scancel"; exit 1; }
grep -q "interrupted, checkpoint written" "$tmp/long-1.out" ||
  { echo "FAIL: the cancelled task did not checkpoint on SIGTERM"; cat "$tmp/long-1.out"; exit 1; }
submit_long --wait --output="$tmp/long-2.out" >/dev/null
grep -q "(resumed from iteration " "$tmp/long-2.out" || { echo "FAIL: no resume"; cat "$tmp/long-2.out"; exit 1; }
# shellcheck disable=SC2086
timeout 30 env -u SLURM_ARRAY_TASK_ID "$cli" --threads 1 batch "$tmp/long.jsonl" --out "$tmp/local-long" $small 2>/dev/null
cmp -s "$tmp/slurm-long/runs/long/mesh.obj" "$tmp/local-long/runs/long/mesh.obj" ||
  { echo "FAIL: the resumed job differs from the uninterrupted one"; exit 1; }
echo "PASS: 3 array tasks gave the outputs of one batch call; a cancelled task resumed to the uninterrupted result"

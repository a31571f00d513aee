#!/usr/bin/env bash
# Tests scripts/slurm/sweep.sbatch against a real Slurm: starts munged, slurmctld and slurmd on
# localhost (no systemd: everything in a temporary folder, free ports, this script's children),
# submits a 4-task array sweep of a small scene, waits for it and for its merge job, compares the
# merged summary.csv with the same sweep run locally (every column but the timings), and stops
# the daemons it started (trap EXIT).
#
#   scripts/slurm/test-local-slurm.sh [PARTICLES_BINARY]      (default: particles on PATH)
#
# Exit 0 passed, 1 failed (the daemons' and jobs' logs are printed), 77 skipped: the Debian
# packages slurm-wlm and munge are not installed (scripts/setup-system.sh installs them), or
# not root (slurmd runs jobs as their owner, which needs root).
# PARTICLES_SLURM_TEST_KEEP=1 keeps the temporary folder (configuration, logs, the sweeps).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
particles=$(command -v "${1:-particles}" || true)
[ -n "$particles" ] && particles=$(realpath "$particles")
[ -x "$particles" ] || { echo "test-local-slurm: no particles binary '${1:-particles}'" >&2; exit 1; }

missing=()
for tool in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$tool" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "test-local-slurm: SKIP: not installed: ${missing[*]} (Debian packages slurm-wlm, munge)"
  exit 77
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "test-local-slurm: SKIP: needs root (slurmd starts jobs as their owner)"
  exit 77
fi
export PATH=$PATH:/usr/sbin

tmp=$(mktemp -d /tmp/particles-slurm-XXXXXX)
chmod 755 "$tmp"
munge_pid="" slurm_pids=()
# Waits up to $1 tenths of a second for the pids that follow to exit.
wait_gone() {
  local tenths=$1 pid
  shift
  for pid in "$@"; do
    while [ "$tenths" -gt 0 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.1; tenths=$((tenths - 1)); done
  done
}
cleanup() {
  local status=$?
  set +e
  # Our daemons only, by the pids this script started (they run in the foreground, as children).
  if [ ${#slurm_pids[@]} -gt 0 ]; then
    scancel --quiet --user=root >/dev/null 2>&1
    scontrol shutdown >/dev/null 2>&1
    wait_gone 50 "${slurm_pids[@]}"
    for pid in "${slurm_pids[@]}"; do kill -0 "$pid" 2>/dev/null && kill -TERM "$pid"; done
    wait_gone 30 "${slurm_pids[@]}"
    for pid in "${slurm_pids[@]}"; do kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"; done
  fi
  if [ -n "$munge_pid" ]; then
    kill -TERM "$munge_pid" 2>/dev/null
    wait_gone 30 "$munge_pid"
    kill -0 "$munge_pid" 2>/dev/null && kill -KILL "$munge_pid"
  fi
  wait 2>/dev/null
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    for f in "$tmp"/log/* "$tmp"/work/*.out; do
      [ -f "$f" ] && { echo "----- $f"; tail -n 25 "$f"; }
    done
  fi
  if [ "${PARTICLES_SLURM_TEST_KEEP:-0}" = 1 ]; then echo "test-local-slurm: kept $tmp"; else rm -rf "$tmp"; fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

fail() { echo "test-local-slurm: FAIL: $*" >&2; exit 1; }
started=$SECONDS

# Two free TCP ports on the loopback (another test, or another session's Slurm, may hold some).
free_port() {
  local port
  for _ in $(seq 100); do
    port=$((20000 + RANDOM % 40000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then echo "$port"; return; fi
  done
  fail "no free port"
}
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))

mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/work"
chmod 755 "$tmp/munge" # munged wants its socket folder searchable by all, not writable
# munge: a fresh key, its own socket; -F keeps it in the foreground, our child.
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged -F --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/socket" --pid-file="$tmp/munge/munged.pid" \
       --seed-file="$tmp/munge/seed" --log-file="$tmp/log/munged.log" >"$tmp/log/munged.out" 2>&1 &
munge_pid=$!
for _ in $(seq 50); do [ -S "$tmp/munge/socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge/socket" ] || fail "munged did not start"

export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<EOF
# A one-node cluster on localhost for this test only.
ClusterName=particlestest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
InactiveLimit=0
MinJobAge=300
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=10 State=UP
EOF
slurmctld -D -i >"$tmp/log/slurmctld.out" 2>&1 &
slurm_pids+=($!)
slurmd -D -N localhost >"$tmp/log/slurmd.out" 2>&1 &
slurm_pids+=($!)
state=""
for _ in $(seq 100); do
  state=$(sinfo -h -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node did not come up (sinfo: '${state}')"
echo "test-local-slurm: munged, slurmctld (port $ctld_port), slurmd (port $slurmd_port) up in $((SECONDS - started)) s"

# A small scene: 120 disks settling in a box, 300 steps per run.
cat >"$tmp/work/scene.toml" <<'EOF'
[world]
size = [40.0, 30.0]

[time]
dt = "auto"
steps = 300
precision = "float64"

[[particles]]
count = 120
radius = [0.5, 0.7]
spawn = "random"
region = [0.0, 5.0, 40.0, 30.0]

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0
EOF
vary=(--vary contacts.damping=1,5,20 --vary contacts.stiffness=1e4,3e4 --seeds 2)

cd "$tmp/work"
array_job=$(PARTICLES=$particles sbatch --parsable --array=0-3 "$here/sweep.sbatch" scene.toml -o sweep "${vary[@]}") ||
  fail "sbatch refused the array"
array_job=${array_job%%;*}
echo "test-local-slurm: submitted array job $array_job (4 tasks)"

# Done when the queue is empty (task 0 submits the merge before the array can end).
for _ in $(seq 600); do
  [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -o %i)" ] || fail "jobs still queued after 120 s: $(squeue -h)"
echo "test-local-slurm: array and merge finished in $((SECONDS - started)) s"

for task in 0 1 2 3; do
  out="particles-sweep-${array_job}_${task}.out"
  [ -f "$out" ] || fail "no output of array task $task ($out)"
  grep -q "shard $task/4 has" "$out" || fail "task $task did not run shard $task/4: $(cat "$out")"
done
merge_out="particles-sweep-${array_job}_merge.out"
[ -f "$merge_out" ] || fail "the merge job left no output ($merge_out)"
grep -q "12 runs merged" "$merge_out" || fail "the merge did not gather 12 runs: $(cat "$merge_out")"
grep -q "merge job" "particles-sweep-${array_job}_0.out" || fail "task 0 did not submit the merge"

# The same sweep here, at once; the tables must agree in every column but the timings.
"$particles" sweep scene.toml -o local "${vary[@]}" -q || fail "the local sweep failed"
physics() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_s" || $i == "particle_steps_per_s") drop[i] = 1 }
           { line = ""; for (i = 1; i <= NF; i++) if (!(i in drop)) line = line $i ","; print line }' "$1"
}
[ "$(wc -l <sweep/summary.csv)" -eq 13 ] || fail "summary.csv has $(wc -l <sweep/summary.csv) lines, not 13"
[ "$(grep -c ',ok,' sweep/summary.csv)" -eq 12 ] || fail "not every run is ok: $(cat sweep/summary.csv)"
if ! diff <(physics sweep/summary.csv) <(physics local/summary.csv) >/dev/null; then
  diff <(physics sweep/summary.csv) <(physics local/summary.csv) | head -n 20 >&2
  fail "the merged Slurm summary differs from the local sweep"
fi
echo "test-local-slurm: PASS: 4-task array (12 runs) + merge equal the local sweep, $((SECONDS - started)) s"

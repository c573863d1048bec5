#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost (munged, slurmctld, slurmd, all private to a
# temporary folder) renders a turntable with the project's job-array script
# (renderer/cli/turntable.sbatch): a 4-task array of a 12-frame turntable, then the assembly
# job; then a task cancelled mid-run, resubmitted alone, and the assembly again.
# Usage: slurm_turntable_test.sh SKINRAY SOURCE_DIR WORK_DIR. Exit 77 (skipped, CTest
# SKIP_RETURN_CODE) only where the daemons cannot start.
set -euo pipefail
skinray=$(realpath "$1")
script=$(realpath "$2/renderer/cli/turntable.sbatch")
work=$3

skip() {
  echo "SKIPPED: $*"
  exit 77
}
fail() {
  echo "FAILED: $*" >&2
  for log in "$work"/log/*.log "$work"/jobs/*.log; do
    [ -f "$log" ] && { echo "--- $log" >&2; tail -n 20 "$log" >&2; }
  done
  exit 1
}

[ "$(id -u)" -eq 0 ] || skip "slurmd must run as root to start jobs (this is uid $(id -u))"
for tool in munged mungekey slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$tool" > /dev/null ||
    skip "$tool not found: install the Debian packages slurm-wlm and munge (.ci/run does)"
done

rm -rf "$work"
mkdir -p "$work"/{munge,state,spool,log,run,jobs}
chmod 700 "$work/munge"
pids=()
stop_daemons() {
  # Jobs first (their processes belong to slurmd's steps), then the daemons, newest first.
  scancel --quiet --full --user=root 2> /dev/null || true
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
  done
}
trap stop_daemons EXIT

# --- munge: a private key and socket -------------------------------------------------------
mungekey -c -k "$work/munge/munge.key" > /dev/null 2>&1 || skip "mungekey cannot make a key"
chmod 600 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/run/munged.pid" --log-file="$work/log/munged.log" \
  --seed-file="$work/munge/munge.seed" > "$work/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 600); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || skip "munged did not start: $(cat "$work/log/munged.out" "$work/log/munged.log" 2> /dev/null)"

# --- slurm: controller and one node, private ports, state and spool ------------------------
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
cpus=$(nproc)
memory_mb=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024))
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" << CONF
ClusterName=skinraytest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerParameters=sched_interval=1
NodeName=localhost CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i -f "$SLURM_CONF" > "$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" > "$work/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 600); do
  state=$(sinfo -h -N -o %t 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] ||
  skip "the one-node cluster did not come up (node state '$state'): $(tail -n 5 "$work"/log/*.out "$work"/log/slurm*.log 2> /dev/null)"
echo "cluster up: $(sinfo -h -o '%P %D %c %t')"

cd "$work/jobs"
export SKINRAY="$skinray" FRAMES=12 SHARDS=4
# sbatch passes this environment (SKINRAY, FRAMES, SHARDS, OUT, GIF, OPTIONS) to the script.

gif_frames() { iinfo -v "$1" | awk '/subimages/ {print $1}'; }

# --- 1. A 4-task array of 12 frames, then the assembly job --------------------------------
small="--size 160x120 --spp 2"
export OUT="$work/jobs/frames" GIF="$work/jobs/turntable.gif" OPTIONS="$small"
array=$(sbatch --parsable --wait --array=0-3 "$script") || fail "the array failed"
sbatch --parsable --wait --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output=skinray-assemble-%j.log "$script" assemble > /dev/null || fail "the assembly job failed"
[ "$(ls "$OUT" | grep -c '^frame_.*\.png$')" -eq 12 ] || fail "not 12 frames: $(ls "$OUT")"
"$skinray" turntable --frames 12 --threads 1 $small -o "$work/alone" > /dev/null
for k in $(seq 0 11); do
  name=$(printf frame_%04d.png "$k")
  cmp -s "$OUT/$name" "$work/alone/$name" ||
    fail "$name of the array differs from the same frame rendered alone"
done
[ "$(gif_frames "$GIF")" = 12 ] || fail "the GIF has $(gif_frames "$GIF") frames, not 12"
grep -q "^kernels: skinning .*, embree " skinray-turntable-"${array}"_0.log ||
  fail "task 0's log names no kernels"
echo "array of 4: 12 frames byte-identical to a single-process render, GIF of 12 frames"

# --- 2. Task 3 cancelled mid-run; resubmitted alone; assembled ---------------------------
# A barrier the test controls, not a race against the clock: while $HOLD exists, task 3 runs
# skinray through a wrapper that renders its first frame (3) only, then waits on a FIFO that
# nobody opens; so scancel always finds it running, and frames 7 and 11 are always missing.
hold="$work/jobs/hold" fifo="$work/jobs/hold.fifo" wrapper="$work/jobs/held_skinray"
mkfifo "$fifo"
touch "$hold"
cat > "$wrapper" << WRAPPER
#!/usr/bin/env bash
set -euo pipefail
if [ "\${SLURM_ARRAY_TASK_ID:-}" != 3 ] || [ ! -e "$hold" ]; then exec "$skinray" "\$@"; fi
args=()
while [ \$# -gt 0 ]; do  # the shard's first frame instead of the whole shard
  case "\$1" in --shard | --shard-count) shift 2 ;; *) args+=("\$1"); shift ;; esac
done
"$skinray" "\${args[@]}" --range 3-3
exec cat "$fifo"  # blocks until scancel ends the task
WRAPPER
chmod +x "$wrapper"
export OUT="$work/jobs/slow" GIF="$work/jobs/slow.gif" OPTIONS="$small" SKINRAY="$wrapper"
array=$(sbatch --parsable --array=0-3 "$script")
assembly=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output=skinray-assemble-%j.log "$script" assemble)
# Waits for events, each bounded only so that a broken cluster fails instead of hanging.
for _ in $(seq 3000); do [ -f "$OUT/frame_0003.png" ] && break; sleep 0.1; done
[ -f "$OUT/frame_0003.png" ] || fail "task 3 did not render its first frame within 300 s"
scancel "${array}_3"
for _ in $(seq 1500); do [ -z "$(squeue -h -j "$array" 2> /dev/null)" ] && break; sleep 0.2; done
[ -z "$(squeue -h -j "$array")" ] || fail "the array did not end"
missing=()
for k in 7 11; do [ -f "$OUT/$(printf frame_%04d.png "$k")" ] || missing+=("$k"); done
[ "${missing[*]}" = "7 11" ] || fail "task 3 was held after frame 3, yet frames ${missing[*]} are missing"
[ ! -f "$GIF" ] || fail "a GIF was made although task 3 was cancelled"
rm "$hold"  # the resubmitted task runs skinray itself
# slurmctld finds the dependency unfulfillable on its next scheduling pass, not at once.
assembly_ended() {
  scontrol show job "$assembly" 2> /dev/null | grep -q "JobState=\(CANCELLED\|FAILED\)" ||
    [ -z "$(squeue -h -j "$assembly" 2> /dev/null)" ]
}
for _ in $(seq 1500); do assembly_ended && break; sleep 0.2; done
assembly_ended ||
  fail "the assembly job is still there: $(scontrol show job "$assembly" | head -n 5)"
before=$(cd "$OUT" && stat -c '%n %i %Y' frame_*.png)
array=$(sbatch --parsable --wait --array=3 "$script") || fail "the resubmitted task failed"
sbatch --parsable --wait --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output=skinray-assemble-%j.log "$script" assemble > /dev/null || fail "the second assembly job failed"
after=$(cd "$OUT" && stat -c '%n %i %Y' frame_*.png)
# Every frame there before is untouched (same inode and time); exactly the missing ones are new.
new=$(comm -13 <(echo "$before") <(echo "$after") | awk '{print $1}' | tr '\n' ' ')
[ -z "$(comm -23 <(echo "$before") <(echo "$after"))" ] || fail "frames rendered before changed"
expected_new=$(for k in "${missing[@]}"; do printf 'frame_%04d.png ' "$k"; done)
[ "$new" = "$expected_new" ] || fail "newly rendered: '$new', expected '$expected_new'"
log=skinray-turntable-"${array}"_3.log
grep -q "^rendered ${#missing[@]} frames\? ($((3 - ${#missing[@]})) already complete, skipped)" \
  "$log" || fail "task 3's log: $(cat "$log")"
[ "$(gif_frames "$GIF")" = 12 ] || fail "the GIF has $(gif_frames "$GIF") frames, not 12"
echo "task 3 cancelled with frames ${missing[*]} missing; resubmitted: only those rendered; GIF of 12"

#!/usr/bin/env bash
# docs/batch.md's Slurm job array and merge job, as written there (only the paths and the array
# size substituted), on a one-node Slurm cluster this test starts itself: its own munged,
# slurmctld and slurmd as the current user, with key, config, ports, state and logs in a temporary
# folder; every daemon is stopped by its PID at the end, also on failure.
#   A  4 scans, 2 shards, merge behind --dependency=afterany: each scan done exactly once, the
#      merged summary complete; timed against the same study as one `handrig batch`.
#   B  6 more scans in the same study: a sphere that must fail, and 5 hands in one shard (a small
#      one, a large one, 3 small ones). That shard is cancelled with scancel once its first scan
#      is complete, then requeued: it resumes without redoing the scans complete before (nor
#      phase A's) and does the others; the sphere is failed with its reason in the merged
#      summary, and its shard's exit status is 1 (so afterok would not fire: docs/batch.md).
# Usage: slurm_test.sh HANDRIG_BIN SOURCE_DIR   (exit 77: skipped, the reason printed)
set -euo pipefail
HANDRIG="$(realpath "$1")"
SOURCE_DIR="$2"
source "$SOURCE_DIR/tests/scaleout/common.sh"
require_commands munged slurmctld slurmd sbatch squeue sinfo scontrol scancel ss

T="$(mktemp -d "${TMPDIR:-/tmp}/handrig-slurm.XXXXXX")"
pids=()
export SLURM_CONF="$T/slurm.conf"
in_t() {  # processes whose working folder is in $T
  local p
  for p in /proc/[0-9]*; do
    case "$(readlink "$p/cwd" 2>/dev/null)" in "$T" | "$T"/*) echo -n "${p#/proc/} " ;; esac
  done
}
cleanup() {
  local rc=$?
  set +e
  cd /
  if [ "${#pids[@]}" -gt 0 ] && [ -f "$SLURM_CONF" ]; then
    # Jobs left by a failure first (their slurmstepd outlives slurmd), then the daemons.
    scancel --quiet --user "$(id -un)" 2>/dev/null
    for _ in $(seq 1 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  # The jobs' slurmstepd outlive slurmd by a moment; they (and any job) work in $T.
  local left
  for _ in $(seq 1 100); do
    left="$(in_t)"
    [ -z "$left" ] && break
    sleep 0.1
  done
  [ -z "$left" ] || { echo "stopping processes still working in $T: $left"; kill -9 $left 2>/dev/null; }
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in "$T"/log/*; do echo "--- $f (last lines)"; tail -n 20 "$f"; done
  fi
  [ "${HANDRIG_KEEP_SCALEOUT:-0}" = 1 ] && echo "kept $T" || rm -rf "$T"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

free_port() {
  local p
  for _ in $(seq 1 100); do
    p=$((20000 + RANDOM % 30000))
    [ -z "$(ss -Htan "sport = :$p")" ] && { echo "$p"; return; }
  done
  fail "no free port"
}

# --- The cluster -----------------------------------------------------------------------------
user="$(id -un)"
host="$(hostname -s)"
mkdir -p "$T/log" "$T/run" "$T/state" "$T/spool"
chmod 755 "$T" "$T/run"  # munged wants its socket folder searchable by all
head -c 1024 /dev/urandom >"$T/munge.key"
chmod 400 "$T/munge.key"
munged --foreground --socket="$T/run/munge.socket" --key-file="$T/munge.key" --log-file="$T/log/munged.log" \
  --pid-file="$T/run/munged.pid" --seed-file="$T/run/munged.seed" >>"$T/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do [ -S "$T/run/munge.socket" ] && break; sleep 0.1; done
[ -S "$T/run/munge.socket" ] || fail "munged did not start"

# The node declares what docs/batch.md's script asks of a node (4 CPUs, 16G, a GPU per task,
# two tasks at once) rather than what this machine has (2 cores, lavapipe): config_overrides takes the declared
# figures, and nothing enforces them (proctrack/linuxproc, task/none, no memory accounting).
# cred_expire is also how long a requeued job waits before it may start again (120 s by
# default); the test starts it at once instead (scontrol update StartTime=now).
ctld_port="$(free_port)"
slurmd_port="$(free_port)"
[ "$slurmd_port" != "$ctld_port" ] || slurmd_port=$((ctld_port + 1))
cat >"$SLURM_CONF" <<EOF
ClusterName=handrigtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/run/munge.socket,cred_expire=10
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
SchedulerParameters=sched_interval=1
KillWait=1
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
GresTypes=gpu
NodeName=$host NodeAddr=127.0.0.1 CPUs=8 RealMemory=32768 Gres=gpu:2 State=UNKNOWN
PartitionName=handrig Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
# Slurm drops a GPU without a device file: two character devices every machine has stand in.
echo "NodeName=$host Name=gpu File=/dev/null,/dev/zero" >"$T/gres.conf"
# Started in $T: the jobs' slurmstepd inherit it as their working folder (see cleanup).
(cd "$T" && exec slurmctld -D -f "$SLURM_CONF") >>"$T/log/slurmctld.out" 2>&1 &
pids+=($!)
(cd "$T" && exec slurmd -D -f "$SLURM_CONF") >>"$T/log/slurmd.out" 2>&1 &
pids+=($!)
idle=0
for _ in $(seq 1 150); do
  if [ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = idle ]; then idle=1; break; fi
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || fail "a daemon exited (pid $p): see the logs below"; done
  sleep 0.2
done
[ "$idle" -eq 1 ] || fail "the node did not become idle within 30 s: sinfo says '$(sinfo -h -o '%T %E' 2>&1)'"
echo "slurm: one-node cluster up ($host, slurmctld port $ctld_port, slurmd port $slurmd_port)"

# --- docs/batch.md's scripts, with the test's paths ------------------------------------------
array_script="$(doc_block '### Slurm job array' 1)"
merge_script="$(doc_block '### Slurm job array' 2)"
array_script="$(substitute "$array_script" /shared/study/scans "$T/study/scans")"
array_script="$(substitute "$array_script" /shared/study/models "$T/study/models")"
array_script="$(substitute "$array_script" '--array=0-15' '--array=0-1')"
merge_script="$(substitute "$merge_script" /shared/study/models "$T/study/models")"
printf '%s\n' "$array_script" >"$T/array.sh"
printf '#!/bin/bash\n%s\n' "$merge_script" >"$T/merge.sh"
export PATH="$(dirname "$HANDRIG"):$PATH"  # the scripts call `handrig`; sbatch passes PATH on

# Job state of $1 (JOBID or JOBID_TASK), e.g. COMPLETED, FAILED, CANCELLED, RUNNING.
job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }
job_exit() { scontrol show job "$1" 2>/dev/null | sed -n 's/.* ExitCode=\([0-9:]*\).*/\1/p' | head -n 1; }
# Waits (at most $2 s) until job $1 has ended.
wait_job() {
  local id="$1" limit="$2" s
  for _ in $(seq 1 $((limit * 10))); do
    s="$(job_state "$id")"
    case "$s" in COMPLETED | FAILED | CANCELLED | TIMEOUT | OUT_OF_MEMORY | NODE_FAIL) return 0 ;; esac
    sleep 0.1
  done
  fail "job $id did not end within $limit s (state '$s'): $(squeue 2>&1)"
}

mkdir -p "$T/study/scans" "$T/phase-a" "$T/phase-b" "$T/extra"
generate_scans "$T/study/scans"
scans=(s1 s2 s3 s4)

# --- A: the study, timed against one handrig batch -------------------------------------------
mkdir -p "$T/warm"
cp "$T/study/scans/s1.ply" "$T/warm/"
warm_up "$T/warm" "$T/warm-out"
t="$(now)"
"$HANDRIG" -q batch "$T/study/scans" -o "$T/single" --jobs 2 >/dev/null || fail "one handrig batch failed"
single_s="$(seconds_since "$t")"

cd "$T/phase-a"
t="$(now)"
array="$(sbatch --parsable "$T/array.sh")" || fail "sbatch of the array failed"
merge="$(sbatch --parsable --dependency="afterany:$array" "$T/merge.sh")" || fail "sbatch of the merge job failed"
wait_job "$merge" 60
slurm_s="$(seconds_since "$t")"
[ "$(job_state "$merge")" = COMPLETED ] || fail "merge job: $(job_state "$merge"): $(cat slurm-"$merge".out)"
for i in 0 1; do
  [ "$(job_state "${array}_$i")" = COMPLETED ] || fail "shard $i: $(job_state "${array}_$i"): $(cat slurm-"${array}_$i".out)"
done
check_study "$T/study/models" done "${scans[@]}"
for s in "${scans[@]}"; do
  [ "$(count_events "$s" done slurm-"${array}"_*.out)" -eq 1 ] || fail "$s: not one 'done' line in the shards' logs"
done
grep -q '^{"handrig_batch":1,"event":"merge",.*"done":4,.*"exit_status":0' "slurm-$merge.out" ||
  fail "the merge job's log has no merge line: $(cat "slurm-$merge.out")"
echo "slurm A: 4 scans done once each across 2 shards, merged summary complete"
echo "slurm: 4 scans, 2 shards: job array + merge job ${slurm_s} s; one handrig batch --jobs 2 ${single_s} s (same run)"

# --- B: a failed scan, and a shard cancelled mid-run and requeued ----------------------------
# Five new scans in one shard, in this order: a small one, a large one (seconds on the device
# stage), three small ones. scancel comes once the first is complete: `exec handrig` gets the
# SIGTERM, lets the scans in flight finish (or Slurm SIGKILLs it after KillWait) and starts no
# new one, so the last ones are left for the requeued shard whichever way it ends.
kill_shard="$(shard_of k01 2)"
new=()
for i in $(seq -w 1 40); do
  [ "$(shard_of "k$i" 2)" = "$kill_shard" ] && new+=("k$i")
  [ "${#new[@]}" -eq 5 ] && break
done
[ "${#new[@]}" -eq 5 ] || fail "not 5 names of k01..k40 in one shard"
for i in 0 1 2 3 4; do
  vertices=20000
  [ "$i" -eq 1 ] && vertices=300000
  "$HANDRIG" -q generate -o "$T/study/scans/${new[i]}.ply" --vertices "$vertices" --seed $((i + 5)) >/dev/null ||
    fail "generate ${new[i]}"
done
"$HANDRIG" -q generate -o "$T/study/scans/ball.ply" --shape sphere --vertices 20000 >/dev/null || fail "generate ball"
ball_shard="$(shard_of ball 2)"
# Reports present, with their modification times (a report is its scan's last output).
reports() { for s in "$@"; do [ -f "$T/study/models/$s.json" ] && stat -c "%n %y" "$T/study/models/$s.json"; done; true; }

cd "$T/phase-b"
array="$(sbatch --parsable "$T/array.sh")" || fail "sbatch of the array failed"
task="${array}_$kill_shard"
first="$T/study/models/${new[0]}.json"
for _ in $(seq 1 600); do [ -f "$first" ] && break; sleep 0.1; done
[ -f "$first" ] || fail "${new[0]} was not complete within 60 s: $(cat slurm-"$task".out 2>&1)"
scancel "$task"
# Until it has ended: nothing of it may still be writing.
wait_job "$task" 30
[ "$(job_state "$task")" = CANCELLED ] || fail "shard $kill_shard: $(job_state "$task") after scancel"
# Slurm must not have lost the shard's handrig (proctrack/linuxproc does not track a process
# whose parent shell has died, hence `exec handrig` in docs/batch.md).
! pgrep -af -- "--shard $kill_shard/2" || fail "the cancelled shard's handrig still runs after the job ended"
complete=()
for s in "${new[@]}"; do [ -f "$T/study/models/$s.json" ] && complete+=("$s"); done
left=()
for s in "${new[@]}"; do [ -f "$T/study/models/$s.json" ] || left+=("$s"); done
[ "${#left[@]}" -gt 0 ] || fail "all of ${new[*]} were complete before the cancel took effect: the test needs more scans"
echo "slurm B: shard $kill_shard cancelled with ${complete[*]} complete, ${left[*]} not"
cp "slurm-$task.out" cancelled.out
before="$(reports "${scans[@]}" "${new[@]}")"
sleep 1.1  # so that a report written again would show a later mtime
scontrol requeue "$task" || fail "scontrol requeue $task failed"
scontrol update JobId="$task" StartTime=now || fail "scontrol update $task StartTime=now failed"
merge="$(sbatch --parsable --dependency="afterany:$array" "$T/merge.sh")" || fail "sbatch of the merge job failed"
wait_job "$merge" 90
# The merge exits 1 too, as a summary with a failed scan does: Slurm says FAILED, 1:0.
[ "$(job_state "$merge")" = FAILED ] && [ "$(job_exit "$merge")" = "1:0" ] ||
  fail "merge job: $(job_state "$merge") $(job_exit "$merge"), want FAILED 1:0: $(cat slurm-"$merge".out)"
[ "$(scontrol show job "$task" | sed -n 's/.*Restarts=\([0-9]*\).*/\1/p')" -ge 1 ] || fail "shard $kill_shard was not requeued"
after="$(reports "${scans[@]}" "${complete[@]}")"
[ "$after" = "$(reports "${scans[@]}" "${complete[@]}" | grep -Ff <(printf '%s\n' "$before"))" ] ||
  fail "reports written again after the requeue: before
$before
after
$after"

shard_summary="$T/study/models/summary-shard-$kill_shard-of-2.csv"
for s in "${complete[@]}"; do
  [ "$(summary_status "$shard_summary" "$s")" = skipped ] || fail "$s redone by the requeued shard: $(cat "$shard_summary")"
done
for s in "${left[@]}"; do
  [ "$(summary_status "$shard_summary" "$s")" = done ] || fail "$s not done by the requeued shard: $(cat "$shard_summary")"
done
for s in "${new[@]}"; do
  [ "$(count_events "$s" done cancelled.out "slurm-${array}"_*.out)" -eq 1 ] || fail "$s: not one 'done' line in the logs"
done
for s in "${scans[@]}"; do
  [ "$(count_events "$s" done cancelled.out "slurm-${array}"_*.out)" -eq 0 ] || fail "$s redone in phase B"
done
[ -z "$(find "$T/study/models" -name '*.tmp*')" ] || fail "temporary files left: $(find "$T/study/models" -name '*.tmp*')"

merged="$T/study/models/summary.csv"
[ "$(summary_status "$merged" ball)" = failed ] || fail "ball not failed in the merged summary: $(cat "$merged")"
grep -q '^ball,failed,"*this does not look like a hand' "$merged" || fail "ball's reason is not in the merged summary: $(cat "$merged")"
[ "$(($(wc -l <"$merged") - 1))" -eq 10 ] || fail "the merged summary does not list 10 scans: $(cat "$merged")"
for s in "${scans[@]}" "${new[@]}"; do
  case "$(summary_status "$merged" "$s")" in done | skipped) ;; *) fail "$s: $(summary_status "$merged" "$s") in the merged summary" ;; esac
done
# A shard with a failed scan exits 1: the merge must hang on afterany, not afterok.
[ "$(job_exit "${array}_$ball_shard")" = "1:0" ] || fail "the shard with ball exited $(job_exit "${array}_$ball_shard"), want 1:0"
grep -q '^{"handrig_batch":1,"event":"merge",.*"failed":1,.*"exit_status":1' "slurm-$merge.out" ||
  fail "the merge job's log has no merge line with the failure: $(cat "slurm-$merge.out")"
echo "slurm B: requeued shard $kill_shard skipped ${complete[*]} and phase A's scans, did ${left[*]}; ball failed with its reason; its shard exited 1"
echo "PASS"

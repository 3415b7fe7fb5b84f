#!/usr/bin/env bash
# The cluster path end to end on a throwaway single-node SLURM on localhost:
#   tests/slurm/run_test.sh BINARY SOURCE_DIR
# Starts munged, slurmctld and slurmd with a configuration, state, spool, logs and ports of their own
# in a temporary folder (no systemd; root in a container is enough), submits the smoke suite with
# scripts/slurm/submit as 4 array tasks, and checks that
#   - a failed task (its shard folder taken by a file) gets the merge job cancelled, not left pending;
#   - submitting again finishes: the other shards resume with nothing to run, the merged runs.csv
#     equals an unsharded run of the suite (all columns but wall_s and cpu_s; trace.csv all but
#     wall_s), the report exists, the job logs are in OUT/slurm/ and not in the submit directory,
#     and each task ran with --jobs 1 (the default of one CPU per task);
#   - a task requeued by hand (scontrol requeue) after its shard was cut short as by a kill resumes
#     it: keeps the finished run and runs only the missing ones, to the same rows;
#   - submitting again with --cpus-per-task=2 resumes every shard with --jobs 2 and nothing to run,
#     and replaces OUT/merged with a merge that still equals the unsharded run.
# Stops every daemon it started and removes the folder on exit. Exits 77 (ctest: skipped) with a
# message where SLURM is not installed or the daemons do not come up.
set -euo pipefail

binary=$(realpath "${1:?usage: run_test.sh BINARY SOURCE_DIR}")
source_dir=$(realpath "${2:?usage: run_test.sh BINARY SOURCE_DIR}")
suite=$source_dir/experiments/suites/smoke.toml
shards=4
wait_s=${PENDUBENCH_SLURM_TEST_WAIT_S:-180}  # s, for each batch of jobs (they take seconds)

skip() {
  echo "SKIP: $*" >&2
  exit 77
}
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/log/*.log "$tmp"/out/slurm/*.out; do
    [[ -f "$f" ]] && { echo "--- $f (last lines)" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}

for tool in munged mungekey slurmctld slurmd sbatch scontrol squeue scancel python3; do
  command -v "$tool" >/dev/null || skip "$tool not found (scripts/setup installs slurm-wlm and munge)"
done
(($(id -u) == 0)) || skip "needs root: slurmd starts each job as its user"
[[ -x "$binary" ]] || { echo "FAIL: $binary is not executable" >&2; exit 1; }

# Nothing from a surrounding SLURM job or cluster may leak in.
for v in $(compgen -v SLURM_ || true); do unset "$v"; done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pendubench-slurm.XXXXXX")
chmod 711 "$tmp"  # munged wants its socket's folders searchable by all
export SLURM_CONF=$tmp/slurm.conf

cleanup() {
  set +e
  if [[ -f "$tmp/slurmctld.pid" ]]; then
    timeout 10 scancel --quiet --full --user="$(id -un)" 2>/dev/null
    for _ in $(seq 20); do [[ -z "$(timeout 5 squeue -h -t running 2>/dev/null)" ]] && break; sleep 0.5; done
  fi
  for pid_file in "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid"; do
    [[ -f "$pid_file" ]] || continue
    pid=$(<"$pid_file")
    kill "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 143' TERM INT HUP  # through the EXIT trap: the daemons are stopped in every case

# Two free TCP ports on this machine, for slurmctld and slurmd.
port_in_use() { ss -Htan 2>/dev/null | awk '{print $4}' | grep -q ":$1\$"; }
port=0
for _ in $(seq 50); do
  p=$((20000 + RANDOM % 20000))
  if ! port_in_use "$p" && ! port_in_use $((p + 1)); then port=$p; break; fi
done
((port > 0)) || skip "no two free TCP ports found"

mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/submit"
mungekey --create --keyfile="$tmp/munge/munge.key" >/dev/null 2>&1 || skip "mungekey could not create a key"
munged --force --socket="$tmp/munge/munge.socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed" ||
  skip "munged did not start (see above)"

cat >"$SLURM_CONF" <<EOF
# A throwaway single-node cluster for tests/slurm/run_test.sh; everything under $tmp.
ClusterName=pendubench-test
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
last_lines() { tail -q -n 3 "$tmp/log/$1.stderr" "$tmp/log/$1.log" 2>/dev/null; }
slurmctld -i >"$tmp/log/slurmctld.stderr" 2>&1 || skip "slurmctld did not start: $(last_lines slurmctld)"
slurmd -N localhost >"$tmp/log/slurmd.stderr" 2>&1 || skip "slurmd did not start: $(last_lines slurmd)"
for i in $(seq 60); do
  [[ "$(timeout 5 sinfo -h -n localhost -o %t 2>/dev/null)" == idle ]] && break
  ((i < 60)) || skip "the node did not become idle in 30 s: $(tail -n 3 "$tmp/log/slurmd.log" 2>/dev/null)"
  sleep 0.5
done
echo "(${SECONDS} s) single-node SLURM up (ports $port, $((port + 1))) in $tmp"

# Waits until every job (array tasks included) of the given ids has ended; prints their states.
wait_ended() {
  local deadline=$((SECONDS + wait_s)) states
  while :; do
    states=$(for j in "$@"; do scontrol -o show job "$j" 2>/dev/null | grep -o 'JobState=[A-Z_]*'; done | sort -u)
    if [[ -n "$states" ]] && ! grep -qE 'PENDING|RUNNING|CONFIGURING|COMPLETING|REQUEUE|SUSPENDED' <<<"$states"; then
      echo "$states"
      return 0
    fi
    ((SECONDS < deadline)) || fail "jobs $* not done after $wait_s s: $(tr '\n' ' ' <<<"$states")"
    sleep 1
  done
}
wait_completed() {
  local states
  states=$(wait_ended "$@")
  [[ "$states" == "JobState=COMPLETED" ]] || fail "jobs $* ended as: $(tr '\n' ' ' <<<"$states")"
}
# scripts/slurm/submit SUITE OUT 4 [OPTIONS] from an empty submit directory; sets array and merge.
submit() {
  local submitted
  submitted=$(cd "$tmp/submit" &&
    PENDUBENCH_BINARY=$binary "$source_dir/scripts/slurm/submit" "$suite" "$out" "$shards" "$@") ||
    fail "submit failed: $submitted"
  array=$(sed -n 's/^array job \([0-9]*\) .*/\1/p' <<<"$submitted")
  merge=$(sed -n 's/.*merge and report job \([0-9]*\).*/\1/p' <<<"$submitted")
  [[ -n "$array" && -n "$merge" ]] || fail "no job ids in the output of submit: $submitted"
}
# The two runs.csv (or trace.csv) files agree in every column but the timing ones, row by row in
# run order (the order the runner sorts into).
same_rows() {
  python3 - "$1" "$2" <<'EOF'
import csv, sys
def rows(path):
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    header, body = table[0], table[1:]
    keep = [i for i, name in enumerate(header) if name not in ("wall_s", "cpu_s")]
    run = header.index("run")
    body.sort(key=lambda r: (int(r[run]), r))
    return [header[i] for i in keep], [[r[i] for i in keep] for r in body]
(ha, a), (hb, b) = rows(sys.argv[1]), rows(sys.argv[2])
if ha != hb:
    sys.exit(f"headers differ: {sys.argv[1]} vs {sys.argv[2]}")
if not a:
    sys.exit(f"{sys.argv[1]}: no rows")
if a != b:
    diff = next(i for i in range(max(len(a), len(b))) if i >= len(a) or i >= len(b) or a[i] != b[i])
    sys.exit(f"{sys.argv[1]} ({len(a)} rows) and {sys.argv[2]} ({len(b)} rows) differ from row {diff + 1} on")
EOF
}

# The reference: the same suite unsharded, on this machine.
"$binary" run "$suite" --jobs 2 --quiet --out "$tmp/unsharded" >/dev/null 2>&1 || fail "the unsharded run failed"
total=$(($(wc -l <"$tmp/unsharded/runs.csv") - 1))
((total >= shards)) || fail "the smoke suite has $total runs, fewer than $shards shards"
shard2_runs=$(awk -F, -v n="$shards" 'NR > 1 && $1 % n == 1' "$tmp/unsharded/runs.csv" | wc -l)

# 1. A failed task: shard 2's folder is taken by a file, so task 2 fails; the merge job is then
# cancelled, not left pending forever.
out=$tmp/out
mkdir -p "$out"
touch "$out/shard-2-of-$shards"
submit
states=$(wait_ended "$array" "$merge")
[[ "$(scontrol -o show job "${array}_2" | grep -o 'JobState=[A-Z]*')" == JobState=FAILED ]] ||
  fail "task 2 did not fail: $(tr '\n' ' ' <<<"$states")"
[[ "$(scontrol -o show job "$merge" | grep -o 'JobState=[A-Z]*')" == JobState=CANCELLED ]] ||
  fail "the merge job was not cancelled after task 2 failed: $(tr '\n' ' ' <<<"$states")"
[[ ! -e "$out/merged" ]] || fail "a merge ran although task 2 failed"
rm "$out/shard-2-of-$shards"
echo "ok (${SECONDS} s): a failed task cancels the merge job"

# 2. Submitting again finishes: shards 1, 3, 4 resume with nothing to run, shard 2 runs, then the
# merge and the report.
submit
wait_completed "$array" "$merge"
same_rows "$tmp/unsharded/runs.csv" "$out/merged/runs.csv" || fail "merged runs.csv differs from the unsharded one"
same_rows "$tmp/unsharded/trace.csv" "$out/merged/trace.csv" || fail "merged trace.csv differs from the unsharded one"
for f in summary.md summary.csv; do [[ -s "$out/merged/$f" ]] || fail "the report's $f is missing"; done
for k in $(seq "$shards"); do
  log=$out/slurm/pendubench-${array}_$k.out
  [[ -f "$log" ]] || fail "no log of task $k in $out/slurm/"
  grep -q "task $k of $shards on .*--jobs 1" "$log" || fail "task $k did not run with --jobs 1: $(head -n 1 "$log")"
  if ((k == 2)); then want="run: $shard2_runs runs finished"; else want="run: 0 runs finished"; fi
  grep -q "$want" "$log" || fail "task $k: wanted '$want', got: $(grep '^run:' "$log")"
done
[[ -f "$out/slurm/pendubench-merge-$merge.out" ]] || fail "no log of the merge job in $out/slurm/"
[[ -z "$(ls -A "$tmp/submit")" ]] || fail "files left in the submit directory: $(ls -A "$tmp/submit")"
echo "ok (${SECONDS} s): submitted again, $shards shards merged, $total runs equal to the unsharded run," \
  "report written, logs in OUT/slurm/"

# 3. Resume: task 2's shard cut short as by a kill -9 in the middle of writing its second row, then
# the task requeued by hand. It must keep the first run and run the others to the same rows (the
# merge of 4. checks the whole again).
shard=$out/shard-2-of-$shards
cp "$shard/runs.csv" "$tmp/shard2-runs.csv"
shard_total=$(($(wc -l <"$shard/runs.csv") - 1))
((shard_total >= 2)) || fail "shard 2 has $shard_total runs; the resume check needs 2"
{ head -n 2 "$tmp/shard2-runs.csv"; sed -n 3p "$tmp/shard2-runs.csv" | head -c 40; } >"$shard/runs.csv"
scontrol requeue "${array}_2" || fail "scontrol requeue ${array}_2 failed"
scontrol -o show job "${array}_2" | grep -q ' Restarts=1 ' || fail "${array}_2 was not requeued"
# SLURM holds a requeued job back for two minutes; the test has no time for that.
scontrol update JobId="${array}_2" StartTime=now || fail "could not lift the requeue delay of ${array}_2"
wait_completed "${array}_2"
log=$out/slurm/pendubench-${array}_2.out
grep -q "task 2 of $shards on .*--jobs 1 (attempt 1)" "$log" || fail "the first attempt is not in the log of ${array}_2"
grep -q "resuming $shard (attempt 2)" "$log" || fail "the requeued task did not resume: $(grep '^run_suite' "$log")"
grep -q "run: $((shard_total - 1)) runs finished .*, 1 already done, $shard_total in shard 2/$shards" "$log" ||
  fail "the requeued task did not run exactly the $((shard_total - 1)) missing runs: $(grep '^run:' "$log")"
same_rows "$tmp/shard2-runs.csv" "$shard/runs.csv" || fail "the resumed shard's runs.csv differs from its first run"
echo "ok (${SECONDS} s): requeued task 2 resumed its shard ($((shard_total - 1)) of $shard_total runs rerun)," \
  "rows unchanged"

# 4. Submitting again into the same OUT, with more CPUs per task: every shard resumes with nothing
# left to run, each task runs with --jobs C, and the new merge (with the resumed shard 2) replaces
# the old one and still equals the unsharded run.
cpus=$(($(nproc) >= 2 ? 2 : 1))
touch "$out/merged/from-before"
submit --cpus-per-task="$cpus"
wait_completed "$array" "$merge"
for k in $(seq "$shards"); do
  log=$out/slurm/pendubench-${array}_$k.out
  grep -q "task $k of $shards on .*--jobs $cpus, resuming" "$log" ||
    fail "task $k: not --jobs $cpus, resuming: $(head -n 1 "$log")"
  grep -q "run: 0 runs finished .*already done" "$log" || fail "task $k ran runs again: $(grep '^run:' "$log")"
done
[[ ! -e "$out/merged/from-before" ]] || fail "the second merge did not replace OUT/merged"
same_rows "$tmp/unsharded/runs.csv" "$out/merged/runs.csv" || fail "after resubmitting the merged runs.csv differs"
same_rows "$tmp/unsharded/trace.csv" "$out/merged/trace.csv" || fail "after resubmitting the merged trace.csv differs"
[[ -s "$out/merged/summary.md" ]] || fail "after resubmitting the report is missing"
[[ -z "$(ls -A "$tmp/submit")" ]] || fail "files left in the submit directory: $(ls -A "$tmp/submit")"
echo "ok (${SECONDS} s): resubmitted with --cpus-per-task=$cpus: every shard resumed with nothing to run," \
  "merge replaced"

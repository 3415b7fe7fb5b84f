#!/bin/bash
# One shard of a pendubench suite per array task. Submit with scripts/slurm/submit (which also
# queues the merge and report step and puts the logs into OUT_DIR/slurm/), or by hand:
#   sbatch --array=1-N [--cpus-per-task=C] scripts/slurm/run_suite.sbatch SUITE.toml OUT_DIR [N]
# Task K of N runs the runs with index % N == K - 1 into OUT_DIR/shard-K-of-N with --jobs C
# (SLURM_CPUS_PER_TASK, 1 by default). N may be left out only for an array 1..N; resubmitting some
# indices (--array=2,5) needs it. Rerunning a failed or requeued task resumes its shard: finished runs
# are kept, only the missing ones run.
#SBATCH --job-name=pendubench
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=slurm-%A_%a.out
#SBATCH --requeue
set -euo pipefail

suite=${1:?usage: run_suite.sbatch SUITE.toml OUT_DIR [N]}
out=${2:?usage: run_suite.sbatch SUITE.toml OUT_DIR [N]}
k=${SLURM_ARRAY_TASK_ID:?not an array job: submit with --array=1-N}
if (($# >= 3)); then
  n=$3
elif [[ "${SLURM_ARRAY_TASK_MIN:-}" == 1 && "${SLURM_ARRAY_TASK_MAX:-}" == "${SLURM_ARRAY_TASK_COUNT:-}" ]]; then
  n=$SLURM_ARRAY_TASK_COUNT
else
  echo "run_suite.sbatch: the array is not 1..N (min ${SLURM_ARRAY_TASK_MIN:-?}, max ${SLURM_ARRAY_TASK_MAX:-?}," \
    "${SLURM_ARRAY_TASK_COUNT:-?} tasks): give N as the third argument" >&2
  exit 2
fi
binary=${PENDUBENCH_BINARY:-build/pendubench}
jobs=${SLURM_CPUS_PER_TASK:-1}

shard_dir="$out/shard-$k-of-$n"
resume=()
if [[ -f "$shard_dir/runs.csv" ]]; then resume=(--resume); fi
restarts=${SLURM_RESTART_COUNT:-0}
echo "run_suite.sbatch: task $k of $n on $(hostname), --jobs $jobs${resume:+, resuming $shard_dir}" \
  "(attempt $((restarts + 1)))"
# SIGTERM from scancel, a requeue or a time limit: the runner finishes its running runs and exits 130.
exec "$binary" run "$suite" --shard "$k/$n" --jobs "$jobs" --out "$shard_dir" "${resume[@]}"

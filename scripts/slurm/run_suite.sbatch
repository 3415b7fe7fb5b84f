#!/bin/bash
# One shard of a pendubench suite per array task. Submit with scripts/slurm/submit (which also
# queues the merge and report step), or by hand:
#   sbatch --array=1-N scripts/slurm/run_suite.sbatch SUITE.toml OUT_DIR [N]
# Task K of N runs the runs with index % N == K - 1 into OUT_DIR/shard-K-of-N. N defaults to
# SLURM_ARRAY_TASK_COUNT (the array must then be 1..N). Rerunning a failed or preempted task
# resumes it: finished runs are kept, only the missing ones run.
#SBATCH --job-name=pendubench
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --output=slurm-%A_%a.out
#SBATCH --requeue
set -euo pipefail

suite=${1:?usage: run_suite.sbatch SUITE.toml OUT_DIR [N]}
out=${2:?usage: run_suite.sbatch SUITE.toml OUT_DIR [N]}
n=${3:-${SLURM_ARRAY_TASK_COUNT:?not an array job: give N}}
k=${SLURM_ARRAY_TASK_ID:?not an array job: submit with --array=1-N}
binary=${PENDUBENCH_BINARY:-build/pendubench}
jobs=${SLURM_CPUS_PER_TASK:-1}

shard_dir="$out/shard-$k-of-$n"
resume=()
if [[ -f "$shard_dir/runs.csv" ]]; then resume=(--resume); fi
# SIGTERM from scancel or a time limit: the runner finishes its running runs and exits 130.
exec "$binary" run "$suite" --shard "$k/$n" --jobs "$jobs" --out "$shard_dir" "${resume[@]}"

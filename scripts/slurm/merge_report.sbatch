#!/bin/bash
# The step after the array: joins the shards of OUT_DIR into OUT_DIR/merged and writes the report.
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge_report.sbatch OUT_DIR
#SBATCH --job-name=pendubench-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%j-merge.out
set -euo pipefail

out=${1:?usage: merge_report.sbatch OUT_DIR}
binary=${PENDUBENCH_BINARY:-build/pendubench}
shopt -s nullglob
shards=("$out"/shard-*)
if (( ${#shards[@]} == 0 )); then echo "no shard folders in $out" >&2; exit 2; fi
"$binary" merge "${shards[@]}" --out "$out/merged"
"$binary" report "$out/merged"

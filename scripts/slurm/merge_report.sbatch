#!/bin/bash
# The step after the array: joins the shards of OUT_DIR into OUT_DIR/merged and writes the report.
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge_report.sbatch OUT_DIR [N]
# With N only the folders shard-K-of-N are joined (OUT_DIR may hold an older split); without it, all.
# A merged folder from an earlier submission is replaced, once the new merge has succeeded.
#SBATCH --job-name=pendubench-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%j-merge.out
set -euo pipefail

out=${1:?usage: merge_report.sbatch OUT_DIR [N]}
n=${2:-}
binary=${PENDUBENCH_BINARY:-build/pendubench}
shopt -s nullglob
if [[ -n "$n" ]]; then shards=("$out"/shard-*-of-"$n"); else shards=("$out"/shard-*-of-*); fi
if ((${#shards[@]} == 0)); then
  echo "merge_report.sbatch: no folders shard-K-of-${n:-N} in $out" >&2
  exit 2
fi
fresh="$out/merged.new-${SLURM_JOB_ID:-$$}"
rm -rf "$fresh"
"$binary" merge "${shards[@]}" --out "$fresh"
rm -rf "$out/merged"
mv "$fresh" "$out/merged"
"$binary" report "$out/merged"

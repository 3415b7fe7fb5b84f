#!/usr/bin/env bash
# Time to a verified solution (issue 11, item 3): one Case A fitness evaluation and one CVODES
# verification timed by bench_case_a, then, right after, the gradient-based methods of
# bench/suites/time_to_solution_*.toml through `pendubench run` on one job (Case A from 20 seeded
# uniform starts; 20 random tip targets from one each; 20000 rollouts a run). Writes OUT/bench.json,
# OUT/runs_case_a.csv, OUT/runs_targets.csv, OUT/load.txt and the summary OUT/summary.md (+ .json).
#   bench/time_to_solution.sh      (BUILD=build, OUT=results/performance/time_to_solution by default)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
OUT=${OUT:-results/performance/time_to_solution}
mkdir -p "$OUT"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
"$BUILD/bench/bench_case_a" --benchmark_filter='BM_FitnessCaseA$|BM_VerifyCaseA' --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_out="$OUT/bench.json" --benchmark_out_format=json >/dev/null
for set in case_a targets; do
  "$BUILD/pendubench" run "bench/suites/time_to_solution_$set.toml" --jobs 1 --out "$tmp/$set" --quiet
  cp "$tmp/$set/runs.csv" "$OUT/runs_$set.csv"
done
echo "$load_start at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end (1, 5, 15 min; 2 cores)" >"$OUT/load.txt"
/usr/bin/python3 bench/time_to_solution.py "$OUT"

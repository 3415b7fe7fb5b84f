#!/bin/sh
# One command for the performance study: our Google Benchmark suite and the scipy baseline in the
# same run, then the comparison (ratio ours vs scipy, with the accuracy of each), the scaling tables
# and the plots, all in results/performance/.
#   bench/run_comparison.sh            (BUILD=build by default; BENCH_ARGS adds benchmark flags)
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
OUT=results/performance
mkdir -p "$OUT"
"$BUILD/bench/bench_case_a" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$OUT/bench.json" --benchmark_out_format=json ${BENCH_ARGS:-}
/usr/bin/python3 bench/baselines/scipy_fitness.py --json "$OUT/scipy.json"
/usr/bin/python3 bench/compare_performance.py "$OUT"
/usr/bin/python3 bench/plot_performance.py "$OUT"

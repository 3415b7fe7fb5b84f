#!/bin/sh
# One command for the performance study, all of results/performance/ in one run: our Google
# Benchmark suite and the scipy baseline (the comparison, with the accuracy of each, the scaling
# tables and the plots), then the suite-scale memory figures, the time to a verified solution and
# the Ipopt profiles. The load average at the start and the end of each part goes to load.txt.
# It writes data only: results/performance/README.md is made from these files afterwards by
# /usr/bin/python3 experiments/readme/readme.py results/performance (its "Regenerate" block).
#   bench/run_comparison.sh            (BUILD=build by default; BENCH_ARGS adds benchmark flags)
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
OUT=results/performance
mkdir -p "$OUT"
load() { echo "$1: load average $(cut -d' ' -f1-3 /proc/loadavg) (1, 5, 15 min; $(nproc) cores), $(date -u +%H:%M:%S) UTC" >>"$OUT/load.txt"; }
echo "# bench/run_comparison.sh, BUILD=$BUILD, commit $(git rev-parse --short HEAD), $(date -u +%F)" >"$OUT/load.txt"
load "start"
"$BUILD/bench/bench_case_a" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$OUT/bench.json" --benchmark_out_format=json ${BENCH_ARGS:-}
load "bench_case_a done"
/usr/bin/python3 bench/baselines/scipy_fitness.py --json "$OUT/scipy.json"
load "scipy baseline done"
/usr/bin/python3 bench/compare_performance.py "$OUT"
/usr/bin/python3 bench/plot_performance.py "$OUT"
BUILD="$BUILD" bench/suite_scale.sh
load "suite_scale done"
BUILD="$BUILD" OUT="$OUT/time_to_solution" bench/time_to_solution.sh
load "time_to_solution done"
BUILD="$BUILD" bench/profile_ipopt.sh
load "end"

#!/usr/bin/env bash
# Peak resident memory and wall time of `pendubench run` for 1000 and 10000 runs (bench/suites/),
# and the 1000-run suite on 1 and 2 jobs. Writes results/performance/suite_scale.md.
#   bench/suite_scale.sh            (BUILD=build by default)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BUILD:-build}/pendubench
out=results/performance/suite_scale.md
measure() {  # suite jobs -> "wall_s peak_rss_kb"
  local dir=/tmp/pendubench_scale_$$
  rm -rf "$dir"
  /usr/bin/time -f "%e %M" -o /tmp/pendubench_time_$$ "$bin" run "$1" --jobs "$2" --out "$dir" --quiet >/dev/null 2>&1
  rm -rf "$dir"
  cat /tmp/pendubench_time_$$
}
read -r w1k1 m1k1 <<<"$(measure bench/suites/scale_1000.toml 1)"
read -r w1k2 m1k2 <<<"$(measure bench/suites/scale_1000.toml 2)"
read -r w10k2 m10k2 <<<"$(measure bench/suites/scale_10000.toml 2)"
{
  echo "# Suite scale: memory and threads (one run of bench/suite_scale.sh)"
  echo
  echo "Runs of the paper's PSO (swarm 20, 200 rollouts each, CVODES verification of every result) on"
  echo "100 random tip targets around Case A. Load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo
  echo "| suite | runs | jobs | wall s | peak RSS MiB |"
  echo "|---|---:|---:|---:|---:|"
  echo "| scale_1000 | 1000 | 1 | $w1k1 | $(( m1k1 / 1024 )) |"
  echo "| scale_1000 | 1000 | 2 | $w1k2 | $(( m1k2 / 1024 )) |"
  echo "| scale_10000 | 10000 | 2 | $w10k2 | $(( m10k2 / 1024 )) |"
  echo
  awk -v a="$w1k1" -v b="$w1k2" 'BEGIN { printf "Suite speedup on 2 jobs: %.2f (parallel efficiency %.2f).\n", a / b, a / b / 2 }'
  awk -v a="$m1k2" -v b="$m10k2" 'BEGIN { printf "Peak RSS, 10000 runs over 1000 runs: %.2f.\n", b / a }'
  echo
  awk -v a="$m1k2" -v b="$m10k2" 'BEGIN { printf "Within 10%% (the target of issue 11): %s.\n", (b <= 1.1 * a ? "yes" : "no") }'
  echo
  echo "Per run the runner keeps nothing but its 32-byte entry of the run list: rows go to disk as they"
  echo "finish and each run's trace is bounded (Objective::kMaxTrace). The last step puts runs.csv and"
  echo "trace.csv in run-list order by an external merge sort (experiments/suite/sorted_rows.h): sorted"
  echo "chunks of 256 KiB of rows, merged from files, so it holds about one chunk whatever the suite's length."
} > "$out"
cat "$out"

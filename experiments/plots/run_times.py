#!/usr/bin/env python3
"""Per case of a run folder: successes, marginal runs, median and 90th-percentile wall time per run
and the median rollout cost, from runs.csv (the table of results/portfolio/README.md).
Usage: /usr/bin/python3 experiments/plots/run_times.py FOLDER [FOLDER ...]"""
import csv
import statistics
import sys


def main(folders):
    print("| folder | case | success | marginal | median wall per run | 90th percentile | median cost |")
    print("|---|---|---|---|---|---|---|")
    for folder in folders:
        with open(f"{folder}/runs.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        for case in sorted({r["case"] for r in rows}):
            runs = [r for r in rows if r["case"] == case]
            wall = sorted(float(r["wall_s"]) for r in runs)
            cost = [int(r["cost"]) for r in runs]
            p90 = wall[max(0, int(0.9 * len(wall)) - 1)]  # nearest rank
            print(f"| {folder} | {case} | {sum(r['success'] == '1' for r in runs)}/{len(runs)} | "
                  f"{sum(r['marginal'] == '1' for r in runs)} | {1000 * statistics.median(wall):.0f} ms | "
                  f"{1000 * p90:.0f} ms | {statistics.median(cost):.0f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])

#!/usr/bin/env python3
"""One fitness evaluation's time for every arm of a random-arm study, at the base fidelity.

Writes FOLDER/fitness_times.csv (instance, links, steps, fitness_s): for each instance of
FOLDER/fixed80/manifest.json (the study's arms at a fixed 80 steps, the cost unit), the median over
5 repetitions of the mean time of one `SteeringProblem.fitness` call (200 calls at the seeded uniform
point of the box), so that a run's wall time can be read in that arm's fitness evaluations. The
times are this machine's, at its load when measured; results/arms/README.md says so.

Run (from the repository root):
  PYTHONPATH=build/python /usr/bin/python3 experiments/plots/arm_fitness_times.py results/arms
"""
import argparse
import csv
import json
import statistics
import sys
import time
from pathlib import Path

import pendubench

REPO = Path(__file__).resolve().parents[2]


def fitness_seconds(problem, calls=200, repetitions=5):
    theta = pendubench.draw_uniform_start(1, problem)
    means = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        for _ in range(calls):
            problem.fitness(theta)
        means.append((time.perf_counter() - t0) / calls)
    return statistics.median(means)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="the study folder (results/arms), holding fixed80/manifest.json")
    a = ap.parse_args(argv)
    folder = Path(a.folder)
    manifest = json.loads((folder / "fixed80" / "manifest.json").read_text())
    suite = REPO / manifest["suite"]["path"]
    rows = []
    for inst in manifest["resolved_instances"]:
        problem = pendubench.SteeringProblem(pendubench.load_instance(str(suite), inst["name"]))
        rows.append([inst["instance"], inst["links"], problem.steps, f"{fitness_seconds(problem):.6e}"])
    with open(folder / "fitness_times.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["instance", "links", "steps", "fitness_s"])
        w.writerows(rows)
    print(f"{folder / 'fitness_times.csv'}: {len(rows)} arms")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

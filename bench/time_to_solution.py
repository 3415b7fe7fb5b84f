#!/usr/bin/env python3
"""Summary of bench/time_to_solution.sh: per group and method, successes (verified ft <= eps0),
median and 90th percentile wall time per run, the same in units of one Case A fitness evaluation
measured in the same run, and each run's wall time against issue 11's target for it: twice its own
rollout cost times that fitness time, plus one verification.

  time_to_solution.py DIR        (DIR holds bench.json, runs_*.csv and load.txt; writes DIR/summary.md, summary.json)
"""
import csv
import json
import pathlib
import sys

import numpy as np


def median_s(bench, name):
    """The median real time in seconds of a Google Benchmark entry."""
    for b in bench["benchmarks"]:
        if b.get("run_name") == name and b.get("aggregate_name") == "median":
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
            return b["real_time"] * scale, b["cpu_time"] * scale
    sys.exit(f"{name}: no median in bench.json")


def main():
    out = pathlib.Path(sys.argv[1])
    bench = json.loads((out / "bench.json").read_text())
    fit_wall, fit_cpu = median_s(bench, "BM_FitnessCaseA")
    ver_wall, ver_cpu = median_s(bench, "BM_VerifyCaseA")
    rows = []
    for f in sorted(out.glob("runs_*.csv")):
        with open(f, newline="") as fh:
            rows += list(csv.DictReader(fh))
    groups = {}
    for r in rows:
        groups.setdefault((r["group"], r["label"]), []).append(r)
    summary = []
    for (group, label), rs in groups.items():
        wall = np.array([float(r["wall_s"]) for r in rs])
        cpu = np.array([float(r["cpu_s"]) for r in rs])
        cost = np.array([float(r["cost"]) for r in rs])
        over = wall / (cost * fit_wall)
        target = wall / (2 * cost * fit_wall + ver_wall)
        summary.append({
            "group": group, "method": label, "runs": len(rs),
            "successes": sum(r["success"] == "1" for r in rs),
            "marginal": sum(r.get("marginal") == "1" for r in rs),
            "errors": sum(r["status"] in ("backend_error", "numerical_failure") for r in rs),
            "wall_ms_median": 1e3 * np.median(wall), "wall_ms_p90": 1e3 * np.percentile(wall, 90),
            "wall_fitness_median": np.median(wall) / fit_wall, "wall_fitness_p90": np.percentile(wall, 90) / fit_wall,
            "cpu_ms_median": 1e3 * np.median(cpu), "cost_median": float(np.median(cost)),
            "wall_over_cost_median": float(np.median(over)),
            "wall_over_target_median": float(np.median(target)),
        })
    load = (out / "load.txt").read_text().strip()
    result = {"fitness_wall_s": fit_wall, "fitness_cpu_s": fit_cpu, "verify_wall_s": ver_wall, "verify_cpu_s": ver_cpu,
              "load": load, "methods": summary}
    (out / "summary.json").write_text(json.dumps(result, indent=1) + "\n")

    lines = [
        "# Time to a verified solution (one run of bench/time_to_solution.sh)", "",
        f"Load average: {load}. One Case A fitness evaluation in the same run (`BM_FitnessCaseA`, median of 5): "
        f"{fit_wall * 1e6:.1f} us wall, {fit_cpu * 1e6:.1f} us CPU; one verification (`BM_VerifyCaseA`, the pair): "
        f"{ver_wall * 1e3:.2f} ms wall.", "",
        "Wall per run is `wall_s` of runs.csv: from the Objective's creation to the method's end, which "
        "includes the reference's check of a point reaching the target (`Budget::confirm_target`) but not a "
        "final verification of a run that never reached it. CPU per run is the worker thread's, verification "
        "included. \"in fitness evals\" is wall / fitness wall time. \"wall / (cost x fitness)\" is the median "
        "over runs of the run's wall over its own rollout cost times the fitness time; \"wall / target\" the "
        "median of its wall over issue 11's target for it, 2 x cost x fitness + one verification (met at <= 1). "
        "Success needs both reference figures <= eps0; marginal runs (the two straddle eps0) are counted apart.", "",
        "| group | method | success | marginal | median wall ms | p90 wall ms | median in fitness evals "
        "| p90 in fitness evals | median CPU ms | median cost | wall / (cost x fitness) | wall / target |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for s in summary:
        lines.append(
            f"| {s['group']} | {s['method']} | {s['successes']}/{s['runs']} | {s['marginal']} | "
            f"{s['wall_ms_median']:.1f} | {s['wall_ms_p90']:.1f} | {s['wall_fitness_median']:.0f} | "
            f"{s['wall_fitness_p90']:.0f} | {s['cpu_ms_median']:.1f} | {s['cost_median']:.0f} | "
            f"{s['wall_over_cost_median']:.2f} | {s['wall_over_target_median']:.2f} |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

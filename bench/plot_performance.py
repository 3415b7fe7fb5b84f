#!/usr/bin/python3
"""Plots of the scaling study from results/performance/bench.json (Google Benchmark medians):
cost vs D, cost and accuracy vs steps (both schemes), reference cost vs horizon, thread scaling."""
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UNIT_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "results/performance"
    with open(os.path.join(out, "bench.json")) as f:
        data = json.load(f)
    b = {}
    for r in data["benchmarks"]:
        if r.get("run_type") == "aggregate" and r.get("aggregate_name") != "median":
            continue
        r["cpu_us"] = r["cpu_time"] * UNIT_US[r["time_unit"]]
        r["real_us"] = r["real_time"] * UNIT_US[r["time_unit"]]
        b[r.get("run_name", r["name"])] = r

    fig, ax = plt.subplots(2, 2, figsize=(10, 8))
    d = list(range(1, 13))
    ax[0, 0].plot(d, [b[f"BM_FitnessVsHarmonics/{k}"]["cpu_us"] for k in d], "o-", label="fitness")
    ax[0, 0].plot(d, [b[f"BM_JacobianVsHarmonics/{k}"]["cpu_us"] for k in d], "s-", label="Jacobian (n = 2D)")
    ax[0, 0].set(xlabel="harmonics D", ylabel="us per evaluation", title="Cost vs D", yscale="log")
    ax[0, 0].legend()

    for scheme, marker in (("Rk4", "o-"), ("Rk6", "^-"), ("Dop853", "s-")):
        rows = sorted((v for k, v in b.items() if k.startswith(f"BM_FitnessVsSteps<{scheme}Scheme>")),
                      key=lambda v: v["steps"])
        ax[0, 1].loglog([r["cpu_us"] for r in rows], [r["terminal_err"] for r in rows], marker,
                        label=scheme.lower())
        for r in rows:
            ax[0, 1].annotate(f"{r['steps']:.0f}", (r["cpu_us"], r["terminal_err"]), fontsize=7)
    ax[0, 1].axhline(1e-8, color="grey", ls=":", lw=1)
    ax[0, 1].set(xlabel="us per fitness", ylabel="terminal error vs CVODES",
                 title="Work-precision (labels: steps)")
    ax[0, 1].legend()

    rows = sorted((v for k, v in b.items() if k.startswith("BM_ReferenceVsHorizon")), key=lambda v: v["horizon_s"])
    ax[1, 0].plot([r["horizon_s"] for r in rows], [r["cpu_us"] for r in rows], "o-")
    ax[1, 0].set(xlabel="horizon s", ylabel="us per run", title="CVODES reference vs horizon")

    labels, speed = [], []
    for name, one, two in (("PSO generation", "BM_PsoGenerationCaseA/1/real_time", "BM_PsoGenerationCaseA/2/real_time"),):
        labels.append(name)
        speed.append(b[one]["real_us"] / b[two]["real_us"])
    labels.append("independent streams")
    speed.append(b["BM_SuiteThroughput/real_time/threads:2"]["items_per_second"]
                 / b["BM_SuiteThroughput/real_time/threads:1"]["items_per_second"])
    ax[1, 1].bar(labels, speed)
    ax[1, 1].axhline(2.0, color="grey", ls=":", lw=1)
    ax[1, 1].axhline(1.8, color="red", ls="--", lw=1)
    ax[1, 1].set(ylabel="speedup 2 threads / 1 thread", title=f"Threads (load avg {data['context'].get('load_avg')})")
    fig.tight_layout()
    path = os.path.join(out, "scaling.png")
    fig.savefig(path, dpi=120)
    print("wrote", path)


if __name__ == "__main__":
    main()

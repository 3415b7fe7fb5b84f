#!/usr/bin/python3
"""Which optimizer finds robust solutions? (results/robustness/): every verified solution of
results/comparison/cases (Cases A and B) re-simulated in closed loop under three perturbations, by
the function `pendubench simulate` runs (SteeringProblem.simulate_closed_loop):
  disturbance      Case C's d1 = 0.2 + 0.1 sin(2 t) N m, observer off
  observer         the same d1, observer of eqs. 20-22 on at the rule's gain
  mismatch         no disturbance, the true arm's a3 10% above the nominal one, observer off
each over [0, tf + 1.5 s], scored by the largest angle error after tf. Per (case, optimizer): the
median with a 95% percentile bootstrap interval (seeded), and the peak torque and tf medians beside.
Deterministic.

    PYTHONPATH=build/python /usr/bin/python3 experiments/plots/robust_solutions.py results/robustness

writes solutions.csv, by_optimizer.csv, by_optimizer.png/.pdf and robust_solutions.md there."""
import csv
import os
import random
import re
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pendubench  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
RUNS = os.path.join(ROOT, "results", "comparison", "cases", "runs.csv")
DISTURBANCE = ("[disturbance]\nterms = [\n  { kind = \"constant\", value = 0.2, start = 0.0 },\n"
               "  { kind = \"sinusoid\", amplitude = 0.1, omega = 2.0, phase = 0.0, start = 0.0 },\n]\n"
               "[observer]\nmargin = 2.0\n")
MISMATCH = "[mismatch]\na3 = 0.1\n"
AFTER_S = 1.5
SCENARIOS = ["disturbance", "observer", "mismatch"]


def perturbed(case_name, extra, tmp):
    text = open(os.path.join(ROOT, "experiments", "cases", f"{case_name}.toml")).read()
    path = os.path.join(tmp, f"{case_name}_{abs(hash(extra))}.toml")
    open(path, "w").write(re.sub(r"\n\[paper\]", "\n" + extra + "\n[paper]", text, count=1)
                          if "[paper]" in text else text + "\n" + extra)
    return pendubench.SteeringProblem(pendubench.load_case(path))


def interval(values, seed, draws=2000):
    rng = random.Random(seed)
    meds = sorted(float(np.median([rng.choice(values) for _ in values])) for _ in range(draws))
    return meds[int(0.025 * (draws - 1))], meds[int(np.ceil(0.975 * (draws - 1)))]


def main(out):
    os.makedirs(out, exist_ok=True)
    runs = [r for r in csv.DictReader(open(RUNS)) if r["success"] == "1"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        problems = {}
        for case in ("case_a", "case_b"):
            problems[(case, "disturbance")] = problems[(case, "observer")] = perturbed(case, DISTURBANCE, tmp)
            problems[(case, "mismatch")] = perturbed(case, MISMATCH, tmp)
        for r in runs:
            base = problems[(r["case"], "mismatch")]
            theta = np.array([float(r[n]) for n in base.names])
            row = {"run": r["run"], "case": r["case"], "label": r["label"], "seed": r["seed"],
                   "tf_s": float(r["tf_s"]), "peak_torque_nm": float(r["peak_torque_nm"])}
            horizon = float(r["tf_s"]) + AFTER_S
            for s in SCENARIOS:
                run = problems[(r["case"], s)].simulate_closed_loop(
                    theta, disturbance=s != "mismatch", observer=s == "observer", horizon=horizon,
                    mismatch=s == "mismatch")
                row[f"{s}_max_angle_error_rad"] = run["max_angle_error_after_tf"]
            rows.append(row)
    with open(os.path.join(out, "solutions.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows({k: repr(v) if isinstance(v, float) else v for k, v in r.items()} for r in rows)
    cells = {}
    for r in rows:
        cells.setdefault((r["case"], r["label"]), []).append(r)
    table = []
    for (case, label), rs in sorted(cells.items()):
        entry = {"case": case, "label": label, "solutions": len(rs),
                 "tf_s_median": float(np.median([r["tf_s"] for r in rs])),
                 "peak_torque_nm_median": float(np.median([r["peak_torque_nm"] for r in rs]))}
        for s in SCENARIOS:
            v = [r[f"{s}_max_angle_error_rad"] for r in rs]
            lo, hi = interval(v, f"{case}:{label}:{s}")
            entry.update({f"{s}_median": float(np.median(v)), f"{s}_lo95": lo, f"{s}_hi95": hi})
        table.append(entry)
    with open(os.path.join(out, "by_optimizer.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows({k: repr(v) if isinstance(v, float) else v for k, v in e.items()} for e in table)
    figure(table, out)
    markdown(table, rows, out)


def figure(table, out):
    fig, axes = plt.subplots(1, 2, figsize=(13, 6), sharex=True)
    for ax, case in zip(axes, ("case_a", "case_b")):
        es = [e for e in table if e["case"] == case and e["solutions"] >= 3]
        es.sort(key=lambda e: e["disturbance_median"])
        y = np.arange(len(es))
        for k, (s, color) in enumerate(zip(SCENARIOS, ("C3", "C0", "C2"))):
            med = np.array([e[f"{s}_median"] for e in es])
            lo = np.array([e[f"{s}_lo95"] for e in es])
            hi = np.array([e[f"{s}_hi95"] for e in es])
            ax.errorbar(med, y + 0.2 * (k - 1), xerr=[med - lo, hi - med], fmt="o", ms=4, color=color, label=s)
        ax.set_yticks(y, [f"{e['label']} ({e['solutions']})" for e in es], fontsize=7)
        ax.set_xscale("log")
        ax.set_xlabel("largest angle error after tf (rad), median [95% CI]")
        ax.set_title(case)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, f"by_optimizer.{ext}"), dpi=120)
    plt.close(fig)


def markdown(table, rows, out):
    lines = [
        "# Which optimizer finds robust solutions?",
        "",
        "Generated by `PYTHONPATH=build/python /usr/bin/python3 experiments/plots/robust_solutions.py "
        "results/robustness` from",
        f"the {len(rows)} verified solutions of results/comparison/cases/runs.csv: each re-simulated by CVODES in closed",
        f"loop over [0, tf + {AFTER_S} s] under Case C's d1 (observer off; observer on at the rule's gain) and under a",
        "10% larger a3 in the true arm (no disturbance), scored by the largest angle error after tf",
        "(solutions.csv). Per case and optimizer with at least 3 solutions: the median and a 95% percentile",
        "bootstrap interval (by_optimizer.csv, by_optimizer.png).",
        "",
        "| case | optimizer | solutions | tf s | peak N m | disturbance, observer off | observer on | a3 +10% |",
        "|---|---|---:|---:|---:|---|---|---|",
    ]
    for e in table:
        if e["solutions"] < 3:
            continue
        cell = lambda s: f"{e[s + '_median']:.3g} [{e[s + '_lo95']:.3g}, {e[s + '_hi95']:.3g}]"
        lines.append(f"| {e['case']} | {e['label']} | {e['solutions']} | {e['tf_s_median']:.3f} | "
                     f"{e['peak_torque_nm_median']:.2f} | {cell('disturbance')} | {cell('observer')} | "
                     f"{cell('mismatch')} |")
    for case in ("case_a", "case_b"):
        es = [e for e in table if e["case"] == case and e["solutions"] >= 3]
        if len(es) < 2:
            continue
        best = min(es, key=lambda e: e["disturbance_hi95"])
        worst = max(es, key=lambda e: e["disturbance_lo95"])
        separated = best["disturbance_hi95"] < worst["disturbance_lo95"]
        rs = [r for r in rows if r["case"] == case]
        corr = np.corrcoef([r["tf_s"] for r in rs], [r["disturbance_max_angle_error_rad"] for r in rs])[0, 1]
        lines += ["", f"{case}: the most and least robust optimizers under the disturbance are {best['label']} "
                  f"(median {best['disturbance_median']:.3g} rad) and {worst['label']} ({worst['disturbance_median']:.3g} rad); "
                  f"their intervals {'do not overlap' if separated else 'overlap'}. Correlation of tf with the error "
                  f"over all {len(rs)} solutions: {corr:.2f}."]
    lines.append("")
    open(os.path.join(out, "robust_solutions.md"), "w").write("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/robustness")

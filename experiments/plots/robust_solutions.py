#!/usr/bin/python3
"""Which optimizer finds robust solutions? Aggregates a `pendubench robustness` study of a runs
folder's verified solutions (experiments/robustness/comparison_cases.toml: every success of
results/comparison/cases under a +-10% model mismatch, with Case C's constant and sinusoidal d1 or
none, the observer off and on at the rule's gain) by case and optimizer:

    build/pendubench robustness experiments/robustness/comparison_cases.toml \
        --out results/robustness/comparison_cases --jobs 2
    /usr/bin/python3 experiments/plots/robust_solutions.py results/robustness/comparison_cases results/robustness

Per solution and setting the study's summary.csv gives the median over its mismatch samples of the
largest angle error at tf and after tf; per (case, optimizer, setting, metric) this script takes the
median over the solutions with a 95% percentile bootstrap interval (seeded by the cell's name, so deterministic),
and the tf and peak torque medians from the runs the solutions came from. Writes by_optimizer.csv
and by_optimizer.png/.pdf into OUT; results/robustness/README.md is made from them."""
import csv
import json
import random
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Per solution and setting, the medians over its samples (summary.csv) this script aggregates: the
# largest joint angle error at tf, and the largest over [tf, horizon].
METRICS = ("angle_error_tf", "max_angle_error_after_tf")
MIN_SOLUTIONS = 3  # a (case, optimizer) with fewer verified solutions is left out of the table
DRAWS = 2000


def interval(values, seed):
    """The 95% percentile bootstrap interval of the median of `values`."""
    rng = random.Random(seed)
    meds = sorted(float(np.median([rng.choice(values) for _ in values])) for _ in range(DRAWS))
    return meds[int(0.025 * (DRAWS - 1))], meds[int(np.ceil(0.975 * (DRAWS - 1)))]


def runs_of(study, manifest):
    """run number -> runs.csv row, for the runs file the study's solutions name (`PATH run N`)."""
    sources = {s["source"].rsplit(" run ", 1)[0] for s in manifest["solutions"] if " run " in s["source"]}
    if len(sources) != 1:
        sys.exit(f"robust_solutions.py: {study}: the solutions come from {len(sources)} runs files; one is needed")
    path = Path(sources.pop())
    if not path.is_file():
        path = (Path(manifest["spec"]["path"]).parent / path).resolve()
    return {r["run"]: r for r in csv.DictReader(open(path))}


def main(study, out):
    study, out = Path(study), Path(out)
    manifest = json.load(open(study / "manifest.json"))
    if not manifest.get("complete"):
        sys.exit(f"robust_solutions.py: {study} is not a complete study (manifest.json: complete false)")
    runs = runs_of(study, manifest)
    source = {s["id"]: runs[s["source"].rsplit(" run ", 1)[1]] for s in manifest["solutions"]}
    settings = manifest["settings"]
    cells = {}
    for r in csv.DictReader(open(study / "summary.csv")):
        if int(r["failed"]):
            sys.exit(f"robust_solutions.py: {study}/summary.csv: {r['solution']} has failed closed loops under "
                     f"'{r['setting']}'; a median over the others would hide them")
        run = source[r["solution"]]
        cells.setdefault((r["case"], run["label"]), {}).setdefault(r["setting"], []).append(
            ({m: float(r[m + "_median"]) for m in METRICS}, run))
    rows = []
    for (case, label), by_setting in sorted(cells.items()):
        solutions = [run for _, run in by_setting[settings[0]]]
        if len(solutions) < MIN_SOLUTIONS:
            continue
        for setting in settings:
            for metric in METRICS:
                values = [v[metric] for v, _ in by_setting[setting]]
                lo, hi = interval(values, f"{case}:{label}:{setting}:{metric}")
                rows.append({"case": case, "label": label, "setting": setting, "metric": metric,
                             "solutions": len(values),
                             "tf_s_median": float(np.median([float(s["tf_s"]) for s in solutions])),
                             "peak_torque_nm_median": float(np.median([float(s["peak_torque_nm"]) for s in solutions])),
                             "median": float(np.median(values)), "lo95": lo, "hi95": hi})
    with open(out / "by_optimizer.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows({k: repr(v) if isinstance(v, float) else v for k, v in r.items()} for r in rows)
    figure(rows, settings, out)


def figure(rows, settings, out):
    rows = [r for r in rows if r["metric"] == "angle_error_tf"]
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(7 * len(cases), 6), sharex=True, squeeze=False)
    for ax, case in zip(axes[0], cases):
        labels = sorted({r["label"] for r in rows if r["case"] == case},
                        key=lambda l: next(r["median"] for r in rows
                                           if r["case"] == case and r["label"] == l and r["setting"] == settings[0]))
        y = np.arange(len(labels))
        for k, setting in enumerate(settings):
            es = [next(r for r in rows if r["case"] == case and r["label"] == l and r["setting"] == setting)
                  for l in labels]
            med = np.array([e["median"] for e in es])
            lo, hi = np.array([e["lo95"] for e in es]), np.array([e["hi95"] for e in es])
            offset = 0.7 * (k - (len(settings) - 1) / 2) / len(settings)
            ax.errorbar(med, y + offset, xerr=[med - lo, hi - med], fmt="o", ms=3, color=f"C{k}", label=setting)
        n = {l: next(r["solutions"] for r in rows if r["case"] == case and r["label"] == l) for l in labels}
        ax.set_yticks(y, [f"{l} ({n[l]})" for l in labels], fontsize=7)
        ax.set_xscale("log")
        ax.set_xlabel("largest joint angle error at tf (rad): median over solutions [95% CI]")
        ax.set_title(case)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(out / f"by_optimizer.{ext}", dpi=120, **({"metadata": {"CreationDate": None}} if ext == "pdf" else {}))
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])

#!/usr/bin/env python3
"""The sensitivity of the comparison's ranking to our assumptions: the data files of results/sensitivity/.

Reads runs.csv of the base folder (results/comparison/cases) and of each variant folder (one suite of
experiments/suites/sensitivity/ run into results/sensitivity/NAME), ranks the optimizer variants in
each by success rate (successes over runs, pooled over the groups, higher is better: a
seed-independent method runs once per instance, so counts would not compare), then ERT in rollout
cost (all runs' cost over the successes, less is better), and compares each ranking with the base one
by Kendall's tau-b, with a 95% percentile bootstrap interval (runs resampled with replacement within
every (group, label) cell of both folders, `--draws` times, seeded). The interval is of tau between
two independently resampled rankings, so even the base against itself gives an interval below 1: that
row ("base, resampled") is the noise floor, and a change matters where its interval lies below it.
Writes OUT/ranking_NAME.csv and OUT/tau.csv; OUT/successes_NAME.csv has each variant's successes per
case group beside the base's; OUT/bound_endings.csv where the failed runs of ceres.lm, ceres.dogleg
and nlopt.ld_lbfgs ended. results/sensitivity/README.md is made from these files by
experiments/readme/readme.py (experiments/readme/sensitivity.py).

Usage: python3 experiments/plots/sensitivity.py BASE OUT NAME=FOLDER [NAME=FOLDER ...] [--draws 1000]
"""
import csv
import math
import random
import sys
from collections import OrderedDict


def load(folder):
    """(group, label) -> list of (success, cost), in file order."""
    cells = OrderedDict()
    with open(f"{folder}/runs.csv", newline="") as f:
        for r in csv.DictReader(f):
            cells.setdefault((r["group"], r["label"]), []).append((r["success"] == "1", float(r["cost"] or 0)))
    return cells


# The local least-squares methods whose failed runs the comparison's README describes by where they ended.
BOUND_METHODS = ("ceres.lm", "ceres.dogleg", "nlopt.ld_lbfgs")


def bound_endings(folder):
    """(failed runs of BOUND_METHODS, those with any parameter on its bound, those with a phase on its
    bound, those with an amplitude on its bound), from runs.csv's ended_at (bound:NAME+NAME...)."""
    failed = on_bound = phase = amplitude = 0
    with open(f"{folder}/runs.csv", newline="") as f:
        for r in csv.DictReader(f):
            if r["label"] not in BOUND_METHODS or r["success"] == "1":
                continue
            failed += 1
            names = r["ended_at"][len("bound:"):].split("+") if r["ended_at"].startswith("bound:") else []
            on_bound += bool(names)
            phase += any(n.startswith("phi") for n in names)
            amplitude += any(n.startswith("A") for n in names)
    return failed, on_bound, phase, amplitude


def scores(cells):
    """label -> (success rate, ERT, successes), pooled over groups."""
    out = OrderedDict()
    for (_, label), runs in cells.items():
        s, c, n = out.get(label, (0, 0.0, 0))
        out[label] = (s + sum(ok for ok, _ in runs), c + sum(cost for _, cost in runs), n + len(runs))
    return OrderedDict((l, (s / n, c / s if s else math.inf, s)) for l, (s, c, n) in out.items())


def ranking(score):
    """Labels best first: higher success rate, then lower ERT, then the label (a fixed tie order)."""
    return sorted(score, key=lambda l: (-score[l][0], score[l][1], l))


def kendall_tau_b(x, y):
    """Kendall's tau-b of two equally long score lists (ties allowed)."""
    n = len(x)
    concordant = discordant = ties_x = ties_y = 0
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy = (x[i] > x[j]) - (x[i] < x[j]), (y[i] > y[j]) - (y[i] < y[j])
            if dx == 0 and dy == 0:
                continue
            if dx == 0:
                ties_x += 1
            elif dy == 0:
                ties_y += 1
            elif dx == dy:
                concordant += 1
            else:
                discordant += 1
    denom = math.sqrt((concordant + discordant + ties_x) * (concordant + discordant + ties_y))
    return (concordant - discordant) / denom if denom else math.nan


def tau(base_cells, var_cells):
    a, b = scores(base_cells), scores(var_cells)
    labels = [l for l in a if l in b]
    # A rank position per label (ties in both keys share the order of the label name: rare).
    ra = {l: k for k, l in enumerate(ranking({l: a[l] for l in labels}))}
    rb = {l: k for k, l in enumerate(ranking({l: b[l] for l in labels}))}
    return kendall_tau_b([-ra[l] for l in labels], [-rb[l] for l in labels])


def resample(cells, rng):
    return OrderedDict((k, [v[rng.randrange(len(v))] for _ in v]) for k, v in cells.items())


def main(argv):
    draws = 1000
    if "--draws" in argv:
        i = argv.index("--draws")
        draws = int(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        sys.exit(__doc__)
    base_dir, out = argv[0], argv[1]
    base = load(base_dir)
    base_rank = ranking(scores(base))
    rows = []

    def interval(name, a, b):
        rng = random.Random(f"{name}:{draws}")
        boot = sorted(t for t in (tau(resample(a, rng), resample(b, rng)) for _ in range(draws)) if not math.isnan(t))
        if not boot:
            return math.nan, math.nan
        return boot[int(0.025 * (len(boot) - 1))], boot[int(math.ceil(0.975 * (len(boot) - 1)))]

    floor = interval("base", base, base)
    for spec in argv[2:]:
        name, folder = spec.split("=", 1)
        var = load(folder)
        s = scores(var)
        rank = ranking(s)
        with open(f"{out}/ranking_{name}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["rank", "label", "successes", "runs", "ert_cost", "base_rank"])
            runs = {l: sum(len(v) for (g, lab), v in var.items() if lab == l) for l in s}
            for k, l in enumerate(rank, 1):
                base_k = base_rank.index(l) + 1 if l in base_rank else ""
                w.writerow([k, l, s[l][2], runs[l], repr(s[l][1]) if s[l][1] != math.inf else "inf", base_k])
        # Per case group: what the change did to each variant's successes.
        with open(f"{out}/successes_{name}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["label", "group", "base_successes", "successes", "runs"])
            for (g, l), v in var.items():
                base_runs = base.get((g, l), [])
                w.writerow([l, g, sum(ok for ok, _ in base_runs) if base_runs else "", sum(ok for ok, _ in v), len(v)])
        t = tau(base, var)
        lo, hi = interval(name, base, var)
        rows.append((name, folder, t, lo, hi))
    with open(f"{out}/bound_endings.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["change", "folder", "failed_runs", "on_bound", "phase_on_bound", "amplitude_on_bound"])
        w.writerow(["base", base_dir, *bound_endings(base_dir)])
        for spec in argv[2:]:
            name, folder = spec.split("=", 1)
            w.writerow([name, folder, *bound_endings(folder)])
    with open(f"{out}/tau.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["change", "folder", "kendall_tau_b", "lo95", "hi95", "draws"])
        w.writerow(["base, resampled", base_dir, "1.0", repr(floor[0]), repr(floor[1]), draws])
        for name, folder, t, lo, hi in rows:
            w.writerow([name, folder, repr(t), repr(lo), repr(hi), draws])


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/env python3
"""Writes results/nlink/README.md from the n-link suite's runs.csv, summary.csv and manifest.json:
how often the default (portfolio) and the leading methods of results/comparison steer planar arms
with any passive joint, with 95% intervals, per passive pattern and per number of links; which
random targets the default missed (and, where free_control/instances.csv exists, whether free
control reaches them); every other optimizer's first look.
Usage: /usr/bin/python3 experiments/plots/nlink_readme.py results/nlink"""
import csv
import json
import math
import sys
from pathlib import Path

PATTERNS = [  # (group, links, label for the tables)
    ("three_link_passive_last", 3, "3 links, joint 3 passive"),
    ("three_link_passive_middle", 3, "3 links, joint 2 passive"),
    ("three_link_passive_first", 3, "3 links, joint 1 passive"),
    ("four_link_passive_third", 4, "4 links, joint 3 passive"),
]
DEFAULT = "portfolio"
CAP = 50000  # the rollout budget the default is held to (success by this cost is read off each run)


def fmt(x):
    return "-" if x is None or not math.isfinite(x) else f"{x:.3g}"


def median(xs):
    xs = sorted(xs)
    if not xs:
        return None
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


def wilson(k, n, z=1.959964):
    """The Wilson score interval of a success rate k / n at 95%."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def rate(k, n):
    lo, hi = wilson(k, n)
    return f"{k}/{n} = {100 * k / n:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}]" if n else "-"


def load(folder):
    for name in ("runs.csv", "summary.csv", "manifest.json"):
        if not (folder / name).is_file():
            sys.exit(f"nlink_readme.py: {folder / name} is missing; run the suite and the report first")
    runs = list(csv.DictReader(open(folder / "runs.csv")))
    summary = list(csv.DictReader(open(folder / "summary.csv")))
    manifest = json.load(open(folder / "manifest.json"))
    for need, rows, cols in (("runs.csv", runs, ("group", "case", "instance", "label", "success", "status", "cost",
                                                 "wall_s", "dimension")),
                             ("summary.csv", summary, ("group", "label", "runs", "successes", "ert_cost"))):
        missing = [c for c in cols if rows and c not in rows[0]]
        if missing:
            sys.exit(f"nlink_readme.py: {folder / need} lacks the column(s) {', '.join(missing)}")
    return runs, summary, manifest


def fitness_timings(folder):
    """The two- and three-link fitness CPU times of fitness_benchmark.json (medians), if present."""
    path = folder / "fitness_benchmark.json"
    if not path.is_file():
        return []
    rows = {b["name"]: b for b in json.load(open(path))["benchmarks"] if b.get("aggregate_name") == "median"}
    two, three = rows.get("BM_FitnessCaseA_median"), rows.get("BM_FitnessThreeLink_median")
    if not two or not three:
        sys.exit(f"nlink_readme.py: {path} lacks the medians of BM_FitnessCaseA and BM_FitnessThreeLink")
    us = {"ns": 1e-3, "us": 1.0, "ms": 1e3}
    t2, t3 = (b["cpu_time"] * us[b["time_unit"]] for b in (two, three))
    return ["", "## Cost of one fitness evaluation", "",
            f"One three-link fitness (passive middle, 16 parameters, DOP853 at 80 steps) takes {t3:.1f} us CPU,",
            f"{t3 / t2:.2f}x one two-link Case A fitness ({t2:.1f} us); medians of 5 repetitions in one run of",
            "",
            "    build/bench/bench_case_a --benchmark_filter='BM_Fitness(CaseA|ThreeLink)$' \\",
            "        --benchmark_repetitions=5 --benchmark_out=results/nlink/fitness_benchmark.json",
            "",
            "(the four-link case and the three-link arm with joint 1 passive step 240 times, 3x as dear per",
            "rollout).", ""]


def free_control_classes(folder):
    """instance -> class from free_control/instances.csv (experiments/plots/nlink_free_control.py)."""
    path = folder / "free_control" / "instances.csv"
    if not path.is_file():
        return None
    return {r["instance"]: r for r in csv.DictReader(open(path))}


def main(folder):
    folder = Path(folder)
    runs, summary, manifest = load(folder)
    by = {(r["group"], r["label"]): r for r in summary}
    labels = list(dict.fromkeys(r["label"] for r in summary))
    per_parameter = manifest.get("budget", {}).get("max_cost_per_parameter")
    dims = {g: int(r["dimension"]) for r in runs for g, _, _ in PATTERNS if r["group"] == g}
    by_links = {}
    for g, n, _ in PATTERNS:
        if g in dims:
            by_links[n] = dims[g]
    budget = (f"{per_parameter} rollouts per free parameter ("
              + ", ".join(f"{per_parameter * d} on {n} links ({d} parameters)" for n, d in sorted(by_links.items()))
              + ")") if per_parameter else f"{manifest.get('budget', {}).get('max_cost', '?')} rollouts"
    done = manifest.get("runs", {}).get("completed", len(runs))
    wall_s = manifest.get("sweep_wall_s")
    jobs = manifest.get("jobs", "?")
    commit = str(manifest.get("git_commit", "?"))[:10]
    reps = {v["label"]: v.get("repetitions") for v in manifest.get("variants", [])}

    def ok(r):
        return r["success"] == "1"

    def ok_by_cap(r):
        return ok(r) and float(r["cost"]) <= CAP

    def marginal(r):
        return r["status"] == "marginal" or r.get("marginal", "0") == "1"

    def committed(r):
        return r["instance"] == "0"

    out = ["# n-link chains: steering planar arms with any passive joint, as statistics", ""]
    out += [
        "Planar chains of uniform rods (no gravity) with one passive joint: three links with the passive",
        "joint last, in the middle (the paper's open problem) and first, and four links with joint 3",
        "passive (experiments/suites/nlink.toml). Per pattern: the committed case, on which the default",
        f"(`{DEFAULT}`) and the leading methods of results/comparison run 10 times each, and 20 seeded",
        f"random targets (joint angles in [-0.6, 0.6] rad) on which `{DEFAULT}` runs once each; every other",
        "registered optimizer runs once per committed case (a first look, one run: 0 or 1).",
        f"Budget scaled for the dimension: {budget}, a Jacobian counting n + 1;",
        f"`{DEFAULT}` is also read at {CAP} rollouts (a run's course does not depend on its budget",
        "until the budget stops it, so a success at cost <= 50 000 is one at that budget).",
        "Success = ft <= eps0 = 1e-10 re-simulated by CVODES (BDF and Adams-Moulton both; a run where",
        "they straddle eps0 is marginal, not a success). Intervals: Wilson 95%. Generated from runs.csv,",
        "summary.csv and manifest.json by experiments/plots/nlink_readme.py; regenerate with:",
        "",
        "    nice build/pendubench run experiments/suites/nlink.toml --jobs 2 --out results/nlink",
        "    build/pendubench report results/nlink",
        "    /usr/bin/python3 experiments/plots/nlink_readme.py results/nlink",
        "",
        "(the fitness timings at the end come from bench/bench_case_a, command there).",
        "",
        f"{done} runs, {jobs} job(s), sweep wall time {fmt(wall_s)} s on 2 shared cores; git {commit}.",
        "",
    ]

    # The default, per pattern and per n.
    d = [r for r in runs if r["label"] == DEFAULT]
    out += [f"## The default: `{DEFAULT}`", "",
            "| pattern | committed case | random targets | all | all, by 50 000 rollouts | median wall s | "
            "median cost of a success |", "|---|---|---|---|---|---|---|"]
    for g, _, name in PATTERNS:
        rs = [r for r in d if r["group"] == g]
        c, t = [r for r in rs if committed(r)], [r for r in rs if not committed(r)]
        out.append(f"| {name} | {rate(sum(map(ok, c)), len(c))} | {rate(sum(map(ok, t)), len(t))} | "
                   f"{rate(sum(map(ok, rs)), len(rs))} | {rate(sum(map(ok_by_cap, rs)), len(rs))} | "
                   f"{fmt(median([float(r['wall_s']) for r in rs]))} | "
                   f"{fmt(median([float(r['cost']) for r in rs if ok(r)]))} |")
    out.append("")
    for n in sorted({n for _, n, _ in PATTERNS}):
        rs = [r for r in d if any(r["group"] == g for g, k, _ in PATTERNS if k == n)]
        out.append(f"- {n} links: {rate(sum(map(ok, rs)), len(rs))} at the run's budget, "
                   f"{rate(sum(map(ok_by_cap, rs)), len(rs))} by {CAP} rollouts; median wall "
                   f"{fmt(median([float(r['wall_s']) for r in rs]))} s per run.")
    out.append("")

    # The random targets the default missed: counted apart, with free control's verdict where known.
    missed = [r for r in d if not committed(r) and not ok(r)]
    classes = free_control_classes(folder)
    out += ["### Random targets the default missed", ""]
    if not missed:
        out += ["None.", ""]
    else:
        out += ["Each one listed, never dropped; " +
                ("the last column is free control's verdict (free_control/instances.csv)."
                 if classes is not None else
                 "free control has not been run on this folder (experiments/plots/nlink_free_control.py "
                 "results/nlink writes free_control/, and this table then says whether free control reaches "
                 "each). None was re-run at ten times the budget."), "",
                "| instance | status | best fast ft | verified ft | cost | free control |", "|---|---|---|---|---|---|"]
        for r in missed:
            name = f"{r['case']}#{r['instance']}"
            fc = classes.get(name, {}).get("class", "not run") if classes is not None else "not run"
            vf = fmt(float(r["verified_ft"])) if r.get("verified_ft") else "-"
            out.append(f"| {name} | {r['status']} | {fmt(float(r['ft'])) if r.get('ft') else '-'} | {vf} | "
                       f"{int(float(r['cost']))} | {fc} |")
        out.append("")

    # Is it the controller or the arm? free_control/ (experiments/plots/nlink_free_control.py).
    if classes is not None:
        fc_readme = (folder / "free_control" / "README.md").read_text().splitlines()
        command = next((l.strip() for l in fc_readme if "nlink_free_control.py" in l and l.startswith("    ")), "")
        out += ["## The controller or the arm? Free control on the instances", "",
                f"The torques free (`pendubench optimal`, verified by CVODES) on {len(classes)} instances; "
                "free_control/README.md says which and how. Regenerated with",
                "", f"    {command}", "",
                "Per pattern: the instances, how many the Fourier family solved, how many only free control",
                "reached, and the Fourier/free minimum-effort ratio at the Fourier solution's tf:", ""]
        out += (folder / "free_control" / "summary.md").read_text().strip().splitlines() + [""]

    # The leading methods on the committed cases, 10 repetitions each.
    lead = [l for l in labels if reps.get(l, 1) and reps.get(l, 1) >= 10]
    out += ["## The leading methods on the committed cases", "",
            "Successes / runs (10 seeded repetitions per case) with 95% intervals; in brackets the ERT, all",
            "runs' cost over the successes, in rollouts:", "",
            "| optimizer | " + " | ".join(n for _, _, n in PATTERNS) + " |", "|---|" + "---|" * len(PATTERNS)]
    for l in lead:
        cells = []
        for g, _, _ in PATTERNS:
            rs = [r for r in runs if r["label"] == l and r["group"] == g and committed(r)]
            k, cost = sum(map(ok, rs)), sum(float(r["cost"]) for r in rs)
            cells.append(f"{rate(k, len(rs))} ({fmt(cost / k) if k else '-'})")
        out.append(f"| {l} | " + " | ".join(cells) + " |")
    out.append("")

    # Every optimizer, from summary.csv (its groups pool a pattern's committed case and its targets).
    def cell(r):
        if r is None:
            return "-"
        s, n, ert = int(r["successes"]), int(r["runs"]), float(r["ert_cost"])
        return f"{s}/{n} ({fmt(ert)})"

    out += ["## Every optimizer", "",
            "Successes / runs per pattern (summary.csv; the default's include its random targets; in brackets",
            "the ERT in rollouts; - when none), and the marginal runs of the sweep:", "",
            "| optimizer | " + " | ".join(n for _, _, n in PATTERNS) + " |", "|---|" + "---|" * len(PATTERNS)]
    for l in labels:
        out.append(f"| {l} | " + " | ".join(cell(by.get((g, l))) for g, _, _ in PATTERNS) + " |")
    out += ["", f"Marginal runs: {sum(map(marginal, runs))} of {len(runs)}."]
    out += fitness_timings(folder)
    out += ["", "Full tables: summary.csv, summary.md, summary.tex; figures in figures/; the verified",
            "solutions of the listed cases in solutions/ (the commands are in the case files' notes).", ""]
    (folder / "README.md").write_text("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])

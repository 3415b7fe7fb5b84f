#!/usr/bin/env python3
"""Writes results/nlink/README.md from the n-link suite's runs.csv, summary.csv and manifest.json:
which optimizers solve the three-link arm with its middle joint passive (the paper's open problem)
and at what cost, and how success falls with the number of links and with the passive pattern.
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
OPEN_PROBLEM = "three_link_passive_middle"


def fmt(x):
    return "-" if x is None or not math.isfinite(x) else f"{x:.3g}"


def median(xs):
    xs = sorted(xs)
    if not xs:
        return None
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


def load(folder):
    for name in ("runs.csv", "summary.csv", "manifest.json"):
        if not (folder / name).is_file():
            sys.exit(f"nlink_readme.py: {folder / name} is missing; run the suite and the report first")
    runs = list(csv.DictReader(open(folder / "runs.csv")))
    summary = list(csv.DictReader(open(folder / "summary.csv")))
    manifest = json.load(open(folder / "manifest.json"))
    for need, rows, cols in (("runs.csv", runs, ("group", "case", "label", "success", "status", "cost", "wall_s")),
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
            ""]


def main(folder):
    folder = Path(folder)
    runs, summary, manifest = load(folder)
    by = {(r["group"], r["label"]): r for r in summary}
    labels = list(dict.fromkeys(r["label"] for r in summary))
    budget = manifest.get("budget", {}).get("max_cost", "?")
    done = manifest.get("runs", {}).get("completed", len(runs))
    wall_s = manifest.get("sweep_wall_s")
    jobs = manifest.get("jobs", "?")
    commit = str(manifest.get("git_commit", "?"))[:10]

    def ok(r):
        return r["success"] == "1"

    def marginal(r):
        return r["status"] == "marginal" or r.get("marginal", "0") == "1"

    out = ["# n-link chains: which optimizers steer a planar arm with any passive joint", ""]
    out += [
        "Every registered optimizer with its default options on planar chains of uniform rods (no",
        "gravity) with one passive joint: three links with the passive joint last, in the middle (the",
        "paper's open problem) and first, and four links with joint 3 passive; per pattern the listed",
        "case and 1 seeded random target (experiments/suites/nlink.toml). A modest budget of",
        f"{budget} rollouts per run (a Jacobian counts n + 1) and 1 repetition: a first look, not yet",
        "statistics (one run per optimizer and instance; a success rate here is 0 or 1 per instance).",
        "Success = ft <= eps0 = 1e-10 re-simulated by CVODES (BDF and Adams-Moulton both; a run where",
        "they straddle eps0 is marginal, not a success). Generated from runs.csv, summary.csv and",
        "manifest.json by experiments/plots/nlink_readme.py; regenerate with:",
        "",
        "    nice build/pendubench run experiments/suites/nlink.toml --jobs 1 --out results/nlink",
        "    build/pendubench report results/nlink",
        "    /usr/bin/python3 experiments/plots/nlink_readme.py results/nlink",
        "",
        "(the fitness timings at the end come from bench/bench_case_a, command there).",
        "",
        f"{done} runs, {jobs} job(s), sweep wall time {fmt(wall_s)} s; git {commit}.",
        "",
    ]

    wins = [r for r in runs if ok(r)]
    solved = [name for g, _, name in PATTERNS if any(r["group"] == g for r in wins)]
    out += [f"In short: {len(wins)} of {len(runs)} runs reach a verified ft <= eps0 at this budget"
            + (f", on {'; '.join(solved)}" if solved else "")
            + f"; by {', '.join(sorted({r['label'] for r in wins})) or 'no optimizer'}.", ""]

    # The open problem: every instance of the passive-middle group, run by run.
    out += ["## The passive-middle arm (the open problem)", ""]
    middle = [r for r in runs if r["group"] == OPEN_PROBLEM]
    for case in dict.fromkeys(r["case"] for r in middle):
        rs = [r for r in middle if r["case"] == case]
        wins = sorted((r for r in rs if ok(r)), key=lambda r: float(r["cost"]))
        out += [f"Instance `{case}`: {len(wins)} of {len(rs)} runs (one per optimizer) reach a verified ft <= eps0"
                + (f", {sum(map(marginal, rs))} marginal." if any(map(marginal, rs)) else "."), ""]
        if wins:
            out += ["| optimizer | rollout cost | wall s | verified ft |", "|---|---|---|---|"]
            out += [f"| {r['label']} | {int(float(r['cost']))} | {fmt(float(r['wall_s']))} | "
                    f"{fmt(float(r['verified_ft'])) if r.get('verified_ft') else '-'} |" for r in wins]
            out.append("")

    # Success by pattern and by n, over all optimizers.
    out += ["## Success by pattern and by number of links", "",
            "Successes / runs over all optimizers and instances, the optimizers with any success, and",
            "the median rollout cost of the successful runs:", "",
            "| pattern | successes / runs | marginal | optimizers with a success | median cost of a success |",
            "|---|---|---|---|---|"]
    for g, _, name in PATTERNS:
        rs = [r for r in runs if r["group"] == g]
        wins = [r for r in rs if ok(r)]
        winners = len({r["label"] for r in wins})
        out.append(f"| {name} | {len(wins)}/{len(rs)} | {sum(map(marginal, rs))} | {winners} of "
                   f"{len({r['label'] for r in rs})} | {fmt(median([float(r['cost']) for r in wins]))} |")
    out.append("")
    for n in sorted({n for _, n, _ in PATTERNS}):
        rs = [r for r in runs if any(r["group"] == g for g, k, _ in PATTERNS if k == n)]
        out.append(f"- {n} links: {sum(map(ok, rs))}/{len(rs)} runs succeed.")
    out.append("")

    # Every optimizer, from summary.csv.
    def cell(r):
        if r is None:
            return "-"
        s, n, ert = int(r["successes"]), int(r["runs"]), float(r["ert_cost"])
        return f"{s}/{n} ({fmt(ert)})"

    out += ["## Every optimizer", "",
            "Successes / runs per pattern (summary.csv; in brackets the ERT, all runs' cost over the",
            "successes, in rollouts; - when none):", "",
            "| optimizer | " + " | ".join(n for _, _, n in PATTERNS) + " |", "|---|" + "---|" * len(PATTERNS)]
    for l in labels:
        out.append(f"| {l} | " + " | ".join(cell(by.get((g, l))) for g, _, _ in PATTERNS) + " |")
    out += fitness_timings(folder)
    out += ["", "Full tables: summary.csv, summary.md, summary.tex; figures in figures/; the verified",
            "solutions of the listed cases in solutions/ (the commands are in the case files' notes).", ""]
    (folder / "README.md").write_text("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])

"""Figures of results/portfolio/README.md: per case of cases/ and targets/, the successes, marginal runs,
median and 90th-percentile wall time per run and the median rollout cost (runs.csv); the runs that
failed; how targets/ compares run for run with portfolio's runs in results/comparison/all; the
portfolio's targets for success and time against these, with the time of one Case A fitness from
results/performance/bench.json."""
import re
import shlex
import statistics
from pathlib import Path

from common import MissingInput, fmt, read_csv, read_json, table

LABEL = "portfolio"
FOLDERS = ("cases", "targets")
NAMES = {"case_a": "Case A", "case_b": "Case B", "targets": "random targets"}  # the table's row names
# The portfolio's targets (goals set for the default solver, not measurements): the share of runs
# that reach a verified eps0, on the paper's cases and on the random targets, and a run's time in
# Case A fitness evaluations.
TARGET_SUCCESS = {"cases": 0.99, "targets": 0.97}
TARGET_EVALUATIONS = 1000
FITNESS_BENCHMARK = ("results/performance/bench.json", "BM_FitnessCaseA_median")
JACOBIAN_BENCHMARK = ("results/performance/bench.json", "BM_JacobianCaseA_median")


def p90(xs):
    """The 90th percentile: the value of rank int(0.9 n) of the sorted list (its nearest rank when 0.9 n is whole)."""
    xs = sorted(xs)
    return xs[max(0, int(0.9 * len(xs)) - 1)]


def attempts(r):
    m = re.match(r"(\d+) attempts", r["message"])
    return int(m.group(1)) if m else None


def ipopt_attempts(r):
    """Attempts of ipopt.multiple_shooting in the run's message (0 where it names none)."""
    m = re.search(r"(\d+) ipopt\.multiple_shooting", r["message"])
    return int(m.group(1)) if m else 0


def per_case(rows):
    """case -> its runs, in the order of the case names."""
    return {c: [r for r in rows if r["case"] == c] for c in sorted({r["case"] for r in rows})}


def run_table(runs_by_folder):
    """The table: per case, successes, marginal runs, median and 90th-percentile wall time, median cost."""
    rows = []
    for rows_of in runs_by_folder.values():
        for case, runs in per_case(rows_of).items():
            wall = [float(r["wall_s"]) for r in runs]
            rows.append([NAMES.get(case, case), f"{sum(r['success'] == '1' for r in runs)}/{len(runs)}",
                         sum(r["marginal"] == "1" for r in runs), f"{1000 * statistics.median(wall):.0f} ms",
                         f"{1000 * p90(wall):.0f} ms", f"{statistics.median(int(r['cost']) for r in runs):.0f}"])
    return table(["", "success", "marginal", "median wall per run", "90th percentile", "median cost"], rows)


def command(manifest):
    words = shlex.split(manifest["command"])
    if "--shard" in words and words[words.index("--shard") + 1] == "1/1":
        i = words.index("--shard")
        words = words[:i] + words[i + 2:]
    return "build/" + " ".join(words)


def bench_us(root, benchmark):
    """CPU time in us of one (file, name) entry of a Google Benchmark JSON file."""
    path, name = benchmark
    rows = {b["name"]: b for b in read_json(root / path)["benchmarks"]}
    b = rows.get(name)
    if b is None:
        raise MissingInput(f"{path} lacks {name}")
    return b["cpu_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]


def against_comparison(root, targets):
    """How many of targets/' runs differ (cost or success) from portfolio's run with the same instance
    and seed in results/comparison/all, and how many have a counterpart there."""
    path = root / "results" / "comparison" / "all" / "runs.csv"
    columns = ("label", "group", "instance", "seed", "cost", "success")
    theirs = {(r["instance"], r["seed"]): r for r in read_csv(path, columns)
              if r["label"] == LABEL and r["group"] == "targets"}
    pairs = [(r, theirs.get((r["instance"], r["seed"]))) for r in targets]
    matched = [(a, b) for a, b in pairs if b is not None]
    return sum(a["cost"] != b["cost"] or a["success"] != b["success"] for a, b in matched), len(matched)


def failures(runs_by_folder):
    failed = [r for rows in runs_by_folder.values() for r in rows if r["success"] != "1"]
    if not failed:
        return "Every run here reaches a verified eps0."
    one = len(failed) == 1
    ends = {"budget_exhausted": "when its budget runs out" if one else "when their budget runs out"}
    items = [f"{r['case']}#{r['instance']} (run {r['run']}) at verified ft {float(r['verified_ft']):.1e}"
             for r in failed]
    why = "; ".join(sorted({ends.get(r["status"], f"with status {r['status']}") for r in failed}))
    return ((f"The run that fails ends {why}: " if one else f"The {len(failed)} runs that fail end {why}: ")
            + ", ".join(items) + ".")


def figures(folder):
    folder = Path(folder)
    root = folder.resolve().parents[1]
    manifests = {f: read_json(folder / f / "manifest.json") for f in FOLDERS}
    runs = {f: read_csv(folder / f / "runs.csv", ("run", "case", "instance", "seed", "success", "marginal", "wall_s",
                                                   "cost", "derivative_rollouts", "dimension", "eps0", "status",
                                                   "verified_ft", "message")) for f in FOLDERS}
    mc, mt = manifests["cases"], manifests["targets"]
    eps0 = sorted({r["eps0"] for rows in runs.values() for r in rows})
    budgets = sorted({m["budget"]["max_cost"] for m in manifests.values()})
    jobs = sorted({m["jobs"] for m in manifests.values()})
    commits = sorted({str(m.get("git_commit", "?"))[:10] for m in manifests.values()})
    dims = sorted({int(r["dimension"]) for rows in runs.values() for r in rows})
    if len(eps0) != 1 or len(budgets) != 1 or len(dims) != 1:
        raise MissingInput("results/portfolio: cases/ and targets/ do not share one eps0, budget and dimension")

    ok = {f: sum(r["success"] == "1" for r in rows) for f, rows in runs.items()}
    n = {f: len(rows) for f, rows in runs.items()}
    met = all(ok[f] >= TARGET_SUCCESS[f] * n[f] for f in FOLDERS)
    costs = {c: statistics.median(int(r["cost"]) for r in rs)
             for rows in runs.values() for c, rs in per_case(rows).items()}
    tries = {c: statistics.median(attempts(r) for r in rs if attempts(r))
             for rows in runs.values() for c, rs in per_case(rows).items()}
    t_us = bench_us(root, FITNESS_BENCHMARK)
    lo, hi = min(costs.values()), max(costs.values())
    walls = {c: [float(r["wall_s"]) * 1e6 / t_us for r in rs] for rows in runs.values() for c, rs in per_case(rows).items()}
    med_evals = [statistics.median(w) for w in walls.values()]
    p90_evals = [p90(w) for w in walls.values()]
    every = [r for rows in runs.values() for r in rows if attempts(r)]
    first = sum(attempts(r) == 1 and r["success"] == "1" for r in every) / len(every)
    past_three = sum(attempts(r) > 3 for r in every) / len(every)
    differ, matched = against_comparison(root, runs["targets"])
    t_evals = lambda r: float(r["wall_s"]) * 1e6 / t_us
    ipopt = [r for r in every if ipopt_attempts(r) > 0]
    cheap = [r for r in every if ipopt_attempts(r) == 0]
    regen = []
    for f in FOLDERS:
        out = f"results/portfolio/{f}"
        regen += [command(manifests[f]), f"build/pendubench report {out}"]
    regen.append("/usr/bin/python3 experiments/readme/readme.py results/portfolio")
    return {
        "regenerate": "\n".join("    " + l for l in regen),
        "cases_repetitions": mc["repetitions"],
        "targets_instances": sum(1 for i in mt.get("resolved_instances", []) if i.get("group") == "targets"),
        "targets_runs": n["targets"],
        "budget": f"{budgets[0]:,}".replace(",", " "),
        "eps0": fmt(float(eps0[0])),
        "jobs": "/".join(map(str, jobs)),
        "sweeps": f"`cases/`: {mc['runs']['completed']} runs in {mc['sweep_wall_s']:.0f} s, `targets/`: "
                  f"{mt['runs']['completed']} runs in {mt['sweep_wall_s']:.0f} s (git {', '.join(commits)})",
        "run_table": run_table(runs),
        "comparison_differ": f"{differ} of the {matched}",
        "failures": failures(runs),
        "fitness_us": f"{t_us:.1f}",
        "fitness_source": f"{FITNESS_BENCHMARK[1].removesuffix('_median')} in {FITNESS_BENCHMARK[0]}",
        "target_evaluations": f"{TARGET_EVALUATIONS:,}".replace(",", " "),
        "target_ms": f"{TARGET_EVALUATIONS * t_us / 1000:.0f}",
        "successes": sum(ok.values()),
        "runs": sum(n.values()),
        "success_targets": f"{100 * TARGET_SUCCESS['cases']:.0f}% and {100 * TARGET_SUCCESS['targets']:.0f}%",
        "success_rates": (f"{100 * ok['cases'] / n['cases']:.0f}% on Cases A and B, "
                          f"{100 * ok['targets'] / n['targets']:.0f}% on the random targets"),
        "success_verdict": "met" if met else "missed",
        "time_verdict": ("met" if max(med_evals) <= TARGET_EVALUATIONS else
                         "missed" if min(med_evals) > TARGET_EVALUATIONS else "met in part"),
        "median_wall_evals": ", ".join(f"{x:,.0f}".replace(",", " ") for x in med_evals),
        "p90_wall_evals": ", ".join(f"{x:,.0f}".replace(",", " ") for x in p90_evals),
        "median_costs": f"{lo:,.0f} to {hi:,.0f}".replace(",", " "),
        "first_attempt": f"{100 * first:.0f}%",
        "past_three": f"{100 * past_three:.0f}%",
        "reach_ipopt": f"{len(ipopt)} of the {len(every)}",
        "ipopt_wall_evals": f"{statistics.median(map(t_evals, ipopt)):,.0f}".replace(",", " ") if ipopt else "-",
        "cheap_wall_evals": f"{statistics.median(map(t_evals, cheap)):,.0f}".replace(",", " ") if cheap else "-",
        "jacobian_rollouts": dims[0] + 1,
        "jacobian_evals": f"{bench_us(root, JACOBIAN_BENCHMARK) / t_us:.1f}",
        "attempts": (f"{fmt(min(tries.values()))} attempt" + ("" if min(tries.values()) == 1 else "s")
                     if min(tries.values()) == max(tries.values()) else
                     f"{fmt(min(tries.values()))} to {fmt(max(tries.values()))} attempts"),
    }

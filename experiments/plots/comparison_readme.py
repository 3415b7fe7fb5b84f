#!/usr/bin/env python3
"""Writes results/comparison/README.md from the two suites' summary.csv and manifest.json files:
success counts and expected running time (ERT, rollout cost) per optimizer, one column per group.
Usage: /usr/bin/python3 experiments/plots/comparison_readme.py results/comparison"""
import csv
import json
import math
import sys
import tomllib
from pathlib import Path


# The scipy adapters in results/comparison/scipy. scipy.shgo (also shipped, pendubench.suite --scipy)
# is left out for its cost: one Case A run at this budget took 34 s (14 s CPU) on the loaded
# development machine, most of it in shgo's own Python.
SCIPY_COMMITTED = ["differential_evolution", "dual_annealing", "direct", "least_squares", "slsqp", "trust_constr"]


def load(folder):
    rows = list(csv.DictReader(open(folder / "summary.csv")))
    return {(r["group"], r["label"]): r for r in rows}, [r["label"] for r in rows if r["group"] == rows[0]["group"]]


def cell(r):
    if r is None:
        return "-"
    ert = float(r["ert_cost"])
    text = f"{int(r['successes'])}/{int(r['runs'])} ({ert:.3g})" if ert != float("inf") else f"{int(r['successes'])}/{int(r['runs'])} (-)"
    marginal = int(r.get("marginal") or 0)
    return text + (f", {marginal} marginal" if marginal else "")


def on_bound_counts(runs_csv, case_file, optimizers):
    """Unsuccessful runs, and those of them ending with a free parameter on a bound of the case."""
    ctl = tomllib.load(open(case_file, "rb"))["controller"]
    bounds = {"w": ctl["w"], "A": ctl["amplitude"], "phi": ctl["phase"]}
    fixed = set(ctl.get("fixed", {}))
    counts = {o: [0, 0] for o in optimizers}
    for r in csv.DictReader(open(runs_csv)):
        if r["optimizer"] not in counts or r["success"] in ("1", "true"):
            continue
        hit = False
        for key, value in r.items():
            kind = "w" if key == "w" else "A" if key[:1] == "A" and key[1:].isdigit() else \
                "phi" if key[:3] == "phi" and key[3:].isdigit() else None
            if kind and value and key not in fixed:
                lo, hi = bounds[kind]
                hit = hit or math.isclose(float(value), lo, abs_tol=1e-9) or math.isclose(float(value), hi, abs_tol=1e-9)
        counts[r["optimizer"]][0] += 1
        counts[r["optimizer"]][1] += hit
    return counts


def same_suite(a, b):
    """Whether two run folders were made from the same suite file (manifest sha256)."""
    return json.load(open(a / "manifest.json"))["suite"]["sha256"] == json.load(open(b / "manifest.json"))["suite"]["sha256"]


def sweep(manifest):
    """How many runs a folder holds, and how long its (last) invocation took."""
    runs = manifest["runs"]
    text = f"{runs['completed']} runs"
    if runs.get("this_invocation", runs["completed"]) != runs["completed"]:
        text += f" (resumed: the last invocation ran {runs['this_invocation']} of them in {manifest['sweep_wall_s']:.0f} s)"
    else:
        text += f" in {manifest['sweep_wall_s']:.0f} s"
    return text + f" (git {manifest.get('git_commit', '?')[:10]})"


def sensitivity_figures(root, cases_dir):
    """The figures the text quotes from results/sensitivity (its ranking, tau and runs files)."""
    sens = root.parent / "sensitivity"
    changes = ["periodic", "w1", "beta1", "eps0_1e-8", "eps0_1e-12", "budget5000", "budget80000"]

    def ranking(name):
        return list(csv.DictReader(open(sens / f"ranking_{name}.csv")))

    def successes(folder):
        rows = list(csv.DictReader(open(folder / "runs.csv")))
        return sum(r["success"] == "1" for r in rows), rows

    def rank_of(rows, label, key="rank"):
        return next(r[key] for r in rows if r["label"] == label)

    tau = {r["change"]: r for r in csv.DictReader(open(sens / "tau.csv"))}
    p5000 = [r for r in successes(sens / "budget5000")[1] if r["label"] == "portfolio"]
    r80000 = ranking("budget80000")
    return {
        "changes": len(changes),
        "portfolio_first": sum(rank_of(ranking(c), "portfolio") == "1" for c in changes),
        "portfolio_5000": f"{sum(r['success'] == '1' for r in p5000)} of {len(p5000)}",
        # A seed-independent method ran once per instance: its rank rests on that many runs.
        "top_80000": ", ".join(r["label"] + (f" ({r['runs']} runs)" if int(r["runs"]) < max(int(x["runs"]) for x in r80000)
                                             else "") for r in r80000[:5]),
        "tau_80000": f"{float(tau['budget80000']['kendall_tau_b']):.2f} [{float(tau['budget80000']['lo95']):.2f}, "
                     f"{float(tau['budget80000']['hi95']):.2f}]",
        "floor": f"[{float(tau['base, resampled']['lo95']):.2f}, {float(tau['base, resampled']['hi95']):.2f}]",
        "ms_base": rank_of(r80000, "ipopt.multiple_shooting", "base_rank"),
        "ms_w1": rank_of(ranking("w1"), "ipopt.multiple_shooting"),
        "ms_80000": rank_of(r80000, "ipopt.multiple_shooting"),
        "total_base": successes(cases_dir)[0],
        "total_periodic": successes(sens / "periodic")[0],
    }


def main(root):
    root = Path(root)
    cases, labels = load(root / "cases")
    broad, _ = load(root / "all")
    # An all/ made before portfolio joined comparison.toml lacks its row; results/portfolio/targets ran
    # it on the same 200 runs (suite name, generator, seeds and instances), so its row fills that cell.
    portfolio_targets = root.parent / "portfolio" / "targets"
    filled = ("targets", "portfolio") not in broad and (portfolio_targets / "summary.csv").exists()
    if filled:
        broad.update({k: v for k, v in load(portfolio_targets)[0].items() if k == ("targets", "portfolio")})
    mc = json.load(open(root / "cases" / "manifest.json"))
    # The scipy optimizers (python3 -m pendubench.suite) as rows of their own: from scipy/ itself, which
    # `merge` combines with cases/ into cases_scipy/ only when both ran the same suite file.
    # The scipy optimizers' rows: from the merged report (which summarises scipy/'s runs unchanged).
    scipy = root / "scipy"
    if (root / "cases_scipy" / "summary.csv").exists():
        merged_rows, merged_labels = load(root / "cases_scipy")
        scipy_labels = [l for l in merged_labels if l.startswith("scipy.")]
        cases.update({k: v for k, v in merged_rows.items() if k[1] in scipy_labels})
        labels += scipy_labels
    local = ["ceres.lm", "ceres.dogleg", "nlopt.ld_lbfgs"]
    bound = on_bound_counts(root / "cases" / "runs.csv", Path("experiments/cases/case_a.toml"), local)
    bound_text = ", ".join(f"{bound[o][1]} of {bound[o][0]} for {o}" for o in local)
    ma = json.load(open(root / "all" / "manifest.json"))
    s = sensitivity_figures(root, root / "cases")
    out = [
        "# Optimizer comparison",
        "",
        "Every registered optimizer with its default options, one budget of 20 000 rollouts per run (a",
        "Jacobian counts n + 1), success = ft <= 1e-10 re-simulated by CVODES with BDF and again with",
        "Adams-Moulton (both figures at or below eps0; a run whose two figures straddle eps0 is marginal,",
        "counted apart). Local methods start from a uniform point of the box drawn from the run's seed.",
        "Regenerate with:",
        "",
        "    build/pendubench run experiments/suites/comparison_cases.toml --jobs 2 --out results/comparison/cases",
        "    build/pendubench report results/comparison/cases",
        "    build/pendubench run experiments/suites/comparison.toml --jobs 2 --out results/comparison/all",
        "    build/pendubench report results/comparison/all",
        "    PYTHONPATH=build/python /usr/bin/python3 -m pendubench.suite experiments/suites/comparison_cases.toml \\",
        *[f"        --optimizer scipy.{f}=pendubench.scipy_optimizers:{f} \\" for f in SCIPY_COMMITTED],
        "        --jobs 2 --out results/comparison/scipy",
        "    build/pendubench merge results/comparison/cases results/comparison/scipy --out results/comparison/cases_scipy",
        "    build/pendubench report results/comparison/cases_scipy",
        "    /usr/bin/python3 experiments/plots/comparison_readme.py results/comparison",
        "",
        f"`cases/`: {sweep(mc)}; `all/`: {sweep(ma)}; the 2-core development machine.",
    ]
    if (scipy / "manifest.json").exists():
        ms = json.load(open(scipy / "manifest.json"))
        out += [
            f"`scipy/`: the scipy.optimize adapters (python/pendubench/scipy_optimizers.py) with the same budget and "
            f"seed rule: {ms['runs']['completed']} runs in {ms['sweep_wall_s']:.0f} s (git {ms.get('git_commit', '?')[:10]}). "
            "scipy.shgo is shipped but left out here for its cost: one Case A run at this budget took 34 s "
            "(14 s CPU), most of it in shgo's own Python.",
        ]
        if not same_suite(root / "cases", scipy):
            out += [
                "`scipy/` ran an earlier version of the suite file (before `portfolio` joined it), so `merge` "
                "refuses to combine it with `cases/` and `cases_scipy/` is the earlier merge; the scipy rows below "
                "come from that merge (the scipy runs unchanged), the other rows from `cases/`.",
            ]
    out += [
        "Each folder has runs.csv, trace.csv, manifest.json, summary.{csv,md,tex} (with Wilson intervals,",
        "bootstrap intervals of ERT, quartiles of ft, tf and peak torque, rank-sum tests with Holm",
        "correction), ECDF and profile CSVs, and figures/.",
        "",
        "Successes / runs and ERT in rollout cost to eps0 (COCO: all runs' cost over the successes; - when none"
        + ("; portfolio's random-target cell from results/portfolio/targets, the same 200 runs):" if filled else "):"),
        "",
        "| optimizer | Case A, 20 seeds | Case B, 20 seeds | 20 random tip targets x 10 seeds |",
        "|---|---|---|---|",
    ]
    def shown(label):  # a seed-independent method ran once per instance (summary.csv says so)
        row = cases.get(("case_a", label)) or broad.get(("targets", label)) or {}
        return label + (" (1 run per instance)" if row.get("seed_independent") == "1" else "")

    for label in labels:
        out.append(f"| {shown(label)} | {cell(cases.get(('case_a', label)))} | {cell(cases.get(('case_b', label)))} | "
                   f"{cell(broad.get(('targets', label)))} |")
    out += [
        "",
        "What the numbers say (read them with their intervals in the summaries; results/sensitivity/README.md",
        "repeats Cases A and B with one of our assumptions changed at a time and says which of these hold):",
        "",
        "- `portfolio` (short constrained local solves from seeded space-filling starts, optimizers/portfolio.h)",
        f"  solves every run here and ranks first under {s['portfolio_first']} of the {s['changes']} changes tried",
        f"  (periodic phases, w down to 1 rad/s, beta = 1, eps0 1e-8 and 1e-12, budgets 5 000 and 80 000; at",
        f"  5 000 rollouts it solves {s['portfolio_5000']}).",
        "- Among single methods the equality-constrained shooting formulations and the exact-gradient local",
        "  methods are the most reliable at this budget: Ipopt on the terminal constraints (single and multiple",
        "  shooting), NLopt's SLSQP and AUGLAG on the same constraints, and L-BFGS / SLSQP on the least-squares",
        f"  fitness. At 80 000 rollouts a run the top five are {s['top_80000']} (results/sensitivity/",
        f"  ranking_budget80000.csv; Kendall tau against this ranking {s['tau_80000']}, noise floor {s['floor']}).",
        f"  Their order moves with every change (multiple shooting ranks {s['ms_base']} here, {s['ms_w1']} with w",
        f"  bounds [1, 10], {s['ms_80000']} at 80 000).",
        "- The paper's PSO rarely reaches 1e-10 within 20 000 rollouts (results/paper: 2/30 on Case A at",
        "  80 000); it gets close (median ft ~1e-7) but refines slowly. The hybrid (PSO, then Ceres LM) keeps",
        "  the global search and fixes part of the refinement.",
        "- Derivative-free global methods (DE variants, CMA-ES, xNES, DIRECT, ISRES, ESCH) mostly end between",
        "  1e-8 and 1e-3 on Case A; CMA-ES often settles with w on its lower bound (tf = pi), and gains with",
        "  w bounds [1, 10].",
        "- Unsuccessful local runs end with a parameter on a box bound (Cases A and B, which share the",
        f"  bounds: {bound_text}). The phase bounds [0, 2 pi] are ours and artificial for a",
        "  periodic parameter: with `controller.phases = \"periodic\"` the successes over all methods rise",
        f"  from {s['total_base']} to {s['total_periodic']} and the failed least-squares runs stop on the amplitude bound",
        "  instead (results/sensitivity/bound_endings.csv).",
        "- DIRECT-L, MLSL-LDS and scipy's DIRECT read no seed (`seed_independent` in the registry, checked both",
        "  ways by the conformance suites): every repetition would be a copy of one run, so each ran once per",
        "  instance and its cells count instances (1 run on Case A, 1 on Case B, 20 on the random targets).",
        "- Errors: nlopt.auglag.eq sometimes ends in NLopt's generic failure; those runs are rows with status",
        "  backend_error, not crashes.",
        "",
    ]
    (root / "README.md").write_text("\n".join(out))


if __name__ == "__main__":
    main(sys.argv[1])

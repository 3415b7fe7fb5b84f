#!/usr/bin/env python3
"""The free-control study (results/optimal_control/): how far the paper's Fourier family is from the
free-control optimum of the same rest-to-rest problem, by `pendubench optimal`.

Inputs (committed): the verified Fourier solutions of results/comparison/cases/runs.csv (Cases A
and B) and results/comparison/all/runs.csv (the 20 random tip targets of
experiments/suites/comparison.toml), the first --per-case distinct solutions of Cases A and B and
--per-target of each target, in run order. For each one:
  (a) the minimum effort (integral of u^2) at the solution's tf, warm-started from it;
  (b) the minimum time at the solution's peak |u|, warm-started from it.
and for Case A (c) the best Fourier effort at tf = 2 pi / 4.57 s as D goes 1..8 (w fixed,
ipopt.shooting with the effort objective from --starts seeded uniform points of the box).

Usage: /usr/bin/python3 experiments/plots/optimal_control.py [--binary build/pendubench]
       [--out results/optimal_control] [--jobs 2] [--per-case 5] [--per-target 3] [--targets 20] [--knots 200]
       [--time-knots 400] [--starts 6]
Writes fourier_vs_free.csv, effort_vs_harmonics.csv, free_case_a.json, summary.{csv,md,tex},
effort_vs_harmonics.{md,tex}, figures/*.png and run.json (the options above); --tables-only rewrites
the summaries from the CSV and JSON files, no solves. README.md is made from these files by
/usr/bin/python3 experiments/readme/readme.py results/optimal_control.
"""
import argparse
import concurrent.futures
import json
import math
import random
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd

CASE_FILES = {"case_a": "experiments/cases/case_a.toml", "case_b": "experiments/cases/case_b.toml"}
SUITE = "experiments/suites/comparison.toml"
TF_SWEEP_S = 2 * math.pi / 4.57  # the printed solution's period (eq. 24)
SWEEP_BUDGET = 20000  # rollouts of each effort-against-D run
OPTIONS = ("jobs", "per_case", "per_target", "targets", "knots", "time_knots", "starts")  # run.json


def exact(v):
    return repr(float(v))


def case_args(row):
    """The `optimal` arguments naming the row's problem: a case file or a suite instance."""
    if row["case"] in CASE_FILES:
        return [CASE_FILES[row["case"]]]
    return [SUITE, "--instance", f"{row['case']}#{int(row['instance'])}"]


def solution_toml(row, d):
    names = ["w"] + [f"A{i}" for i in range(1, d + 1)] + [f"phi{i}" for i in range(1, d + 1)]
    body = "\n".join(f"{n} = {exact(row[n])}" for n in names)
    return f'case = "{row["case"]}"\noptimizer = "{row["optimizer"]}"\n# seed {int(row["seed"])}\n\n[theta]\n{body}\n'


def select(runs_csv, per_instance, groups, max_instances=None):
    d = pd.read_csv(runs_csv)
    if max_instances is not None:
        d = d[d.instance <= max_instances]  # generated instances are numbered from 1
    s = d[(d.success == 1) & d.group.isin(groups)].copy()
    # Distinct solutions: the same tf and effort to 4 digits is the same local solution.
    s["key"] = s.tf_s.round(4).astype(str) + "/" + s.effort.round(4).astype(str)
    s = s.drop_duplicates(["case", "instance", "key"]).sort_values("run", kind="stable")
    return s.groupby(["case", "instance"], sort=False).head(per_instance)


def run(binary, args):
    # The study fixes its meshes: no refinement past --knots (the committed tables are at N and 2N).
    if "--knots" in args and "--max-knots" not in args:
        args = [*args, "--max-knots", args[args.index("--knots") + 1]]
    p = subprocess.run([binary, "optimal", *args, "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"pendubench optimal {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def study_row(binary, knots, time_knots, row, tmp):
    sol = Path(tmp) / f"run{int(row['run'])}_{row['case']}_{int(row['instance'])}.toml"
    sol.write_text(solution_toml(row, 4))
    base = case_args(row) + ["--start-from", str(sol)]
    eff = run(binary, base + ["--knots", str(knots), "--objective", "effort", "--tf", exact(row["tf_s"])])
    tim = run(binary, base + ["--knots", str(time_knots), "--objective", "time", "--umax", exact(row["peak_torque_nm"])])
    print(f"{row['case']}#{int(row['instance'])} run {int(row['run'])}: effort ratio {row['effort'] / eff['objective_value']:.4g},"
          f" time ratio {row['tf_s'] / tim['tf_s']:.4g}", file=sys.stderr, flush=True)
    return {
        "group": row["group"], "instance": f"{row['case']}#{int(row['instance'])}" if row["case"] not in CASE_FILES else row["case"],
        "optimizer": row["optimizer"], "seed": int(row["seed"]), "fourier_tf_s": row["tf_s"],
        "fourier_effort": row["effort"], "fourier_peak_nm": row["peak_torque_nm"], "fourier_verified_ft": row["verified_ft"],
        "free_effort": eff["objective_value"], "free_effort_2n": eff["mesh"]["objective_value"],
        "effort_mesh_difference": eff["mesh"]["relative_difference"], "effort_mesh_agrees": eff["mesh"]["agrees"],
        "effort_ipopt": eff["ipopt"]["status"], "effort_verified_ft": eff["verified"]["ft"], "effort_success": eff["success"],
        "effort_ratio": row["effort"] / eff["objective_value"],
        "free_tf_s": tim["tf_s"], "free_tf_2n_s": tim["mesh"]["tf_s"], "time_mesh_difference": tim["mesh"]["relative_difference"],
        "time_mesh_agrees": tim["mesh"]["agrees"], "time_ipopt": tim["ipopt"]["status"],
        "time_peak_nm": tim["verified"]["peak_torque_nm"], "time_verified_ft": tim["verified"]["ft"],
        "time_success": tim["success"], "time_ratio": row["tf_s"] / tim["tf_s"],
        # The singular arc's regularisation (optimal --objective time): the effort weight kept, the
        # unregularised minimum tf beside it, and the kept torque's sign changes at the nodes.
        "time_effort_weight": (tim.get("regularisation") or {}).get("effort_weight", 0.0),
        "time_unregularised_tf_s": (tim.get("regularisation") or {}).get("unregularised_tf_s", tim["tf_s"]),
        "time_regularisation_cost": (tim["tf_s"] / (tim.get("regularisation") or {}).get("unregularised_tf_s", tim["tf_s"])) - 1,
        "time_sign_changes": max(tim.get("torque_sign_changes") or [0]),
    }


def harmonics_case(d, w, tmp):
    text = Path(CASE_FILES["case_a"]).read_text()
    text = re.sub(r"harmonics = \d+", f"harmonics = {d}", text)
    text = re.sub(r"fixed = \{[^}]*\}", f"fixed = {{ phi1 = 0.0, w = {exact(w)} }}", text)
    text = re.sub(r"\[paper\][\s\S]*", "", text)  # the printed solution has D = 4
    path = Path(tmp) / f"case_a_d{d}.toml"
    path.write_text(text)
    return path


def sweep_row(binary, d, start_index, tmp):
    w = 2 * math.pi / TF_SWEEP_S
    case = harmonics_case(d, w, tmp)
    rng = random.Random(1000 * d + start_index)  # the start of each (D, start) pair, reproducibly
    start = [rng.uniform(-10, 10) for _ in range(d)] + [rng.uniform(0, 2 * math.pi) for _ in range(d - 1)]
    args = [binary, "solve", str(case), "--optimizer", "ipopt.shooting", "--set", "objective=effort",
            "--budget", str(SWEEP_BUDGET), "--json"]
    if start:
        args += ["--start", ",".join(exact(v) for v in start)]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    r = json.loads(p.stdout)
    v = r["verified"]
    return {"harmonics": d, "start": start_index, "status": r["status"], "success": r["success"],
            "verified_ft": v["ft"], "effort": v["effort"], "tf_s": v["tf_s"]}


def latex(df):
    cols = list(df.columns)
    lines = ["\\begin{tabular}{" + "l" + "r" * (len(cols) - 1) + "}", " & ".join(c.replace("_", "\\_") for c in cols) + " \\\\", "\\hline"]
    for _, r in df.iterrows():
        lines.append(" & ".join(f"{v:.4g}" if isinstance(v, float) else str(v).replace("_", "\\_").replace("#", "\\#") for v in r) + " \\\\")
    return "\n".join(lines + ["\\end{tabular}", ""])


def markdown(df):
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r) + " |")
    return "\n".join(lines) + "\n"


def summarise(rows):
    out = []
    for group, g in [("all", rows)] + list(rows.groupby("group", sort=False)):
        ok = g[g.effort_success & g.effort_mesh_agrees]
        okt = g[g.time_success & g.time_mesh_agrees]
        out.append({
            "group": group, "solutions": len(g),
            "effort_verified": len(ok), "effort_ratio_median": ok.effort_ratio.median() if len(ok) else math.nan,
            "effort_ratio_q1": ok.effort_ratio.quantile(0.25) if len(ok) else math.nan,
            "effort_ratio_q3": ok.effort_ratio.quantile(0.75) if len(ok) else math.nan,
            "effort_ratio_min": ok.effort_ratio.min() if len(ok) else math.nan,
            "time_verified": len(okt), "time_ratio_median": okt.time_ratio.median() if len(okt) else math.nan,
            "time_ratio_q1": okt.time_ratio.quantile(0.25) if len(okt) else math.nan,
            "time_ratio_q3": okt.time_ratio.quantile(0.75) if len(okt) else math.nan,
            "time_ratio_min": okt.time_ratio.min() if len(okt) else math.nan,
            # The interpolant's peak (fine grid) over the bound imposed at knots and midpoints.
            "time_peak_over_bound_median": (okt.time_peak_nm / okt.fourier_peak_nm).median() if len(okt) else math.nan,
        })
    return pd.DataFrame(out)


def figures(out, binary, knots, time_knots, rows, sweep, free, tmp):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no figures", file=sys.stderr)
        return []
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    made = []
    # Torque profiles: the first Case A Fourier solution, its free-effort and free-time optima.
    a = rows[rows.group == "case_a"]
    if len(a):
        r = a.iloc[0]
        runs = pd.read_csv("results/comparison/cases/runs.csv")
        src = runs[(runs.optimizer == r.optimizer) & (runs.seed == r.seed) & (runs.case == "case_a")].iloc[0]
        sol = Path(tmp) / "profile.toml"
        sol.write_text(solution_toml(src, 4))
        fig, ax = plt.subplots(figsize=(7, 4))
        t = [src.tf_s * k / 400 for k in range(401)]
        u = [sum(src[f"A{i}"] * math.sin(i * src.w * x + src[f"phi{i}"]) for i in range(1, 5)) for x in t]
        ax.plot(t, u, label=f"Fourier, D = 4 ({src.optimizer}): effort {src.effort:.3g}")
        for objective, extra, style in [("effort", ["--tf", exact(src.tf_s), "--knots", str(knots)], "--"),
                                        ("time", ["--umax", exact(src.peak_torque_nm), "--knots", str(time_knots)], ":")]:
            d = Path(tmp) / f"profile_{objective}"
            run(binary, [CASE_FILES["case_a"], "--start-from", str(sol), "--objective", objective, "--out", str(d), *extra])
            c = pd.read_csv(d / "controls.csv", comment="#")
            rep = json.load(open(d / "report.json"))
            label = f"free, min effort: {rep['effort']:.3g}" if objective == "effort" else f"free, min time at |u| <= {src.peak_torque_nm:.3g}: tf {rep['tf_s']:.3g} s"
            ax.plot(c.t_s, c.tau1_nm, style, label=label)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("u (N m)")
        ax.set_title("Case A: torque profiles")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(fig_dir / "torque_profiles.png", dpi=120)
        plt.close(fig)
        made.append("figures/torque_profiles.png")
    if len(sweep):
        best = sweep[sweep.success].groupby("harmonics").effort.min()
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(best.index, best.values, "o-", label="best verified Fourier solution")
        ax.axhline(free["objective_value"], color="k", ls="--", label="free control (collocation)")
        ax.set_xlabel("harmonics D")
        ax.set_ylabel("effort, integral of u^2 (N^2 m^2 s)")
        ax.set_yscale("log")
        ax.set_title(f"Case A at tf = {TF_SWEEP_S:.4f} s")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(fig_dir / "effort_vs_harmonics.png", dpi=120)
        plt.close(fig)
        made.append("figures/effort_vs_harmonics.png")
    return made


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default="build/pendubench")
    ap.add_argument("--out", default="results/optimal_control")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--per-case", type=int, default=5, help="distinct solutions of Cases A and B each")
    ap.add_argument("--per-target", type=int, default=3, help="distinct solutions of each random target")
    ap.add_argument("--targets", type=int, default=20, help="the first TARGETS random targets (targets#1..)")
    ap.add_argument("--knots", type=int, default=200, help="intervals for the effort optima")
    ap.add_argument("--time-knots", type=int, default=400,
                    help="intervals for the time optima (bang-bang: the switches inside intervals need a finer mesh)")
    ap.add_argument("--starts", type=int, default=6)
    ap.add_argument("--tables-only", action="store_true",
                    help="rewrite the summaries from the committed CSV and JSON files, no solves")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.tables_only:  # the committed CSVs and JSON, no solves
        rows = pd.read_csv(out / "fourier_vs_free.csv", float_precision="round_trip")
        sweep = pd.read_csv(out / "effort_vs_harmonics.csv", float_precision="round_trip")
        free_sweep = json.load(open(out / "free_case_a.json"))
    else:
        picked = pd.concat([select("results/comparison/cases/runs.csv", a.per_case, ["case_a", "case_b"]),
                            select("results/comparison/all/runs.csv", a.per_target, ["targets"], a.targets)])
        # The options the README's command states (the sweep's budget beside them).
        (out / "run.json").write_text(json.dumps({k: getattr(a, k) for k in OPTIONS} | {"sweep_budget": SWEEP_BUDGET},
                                                 indent=2) + "\n")
        with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
            rows = list(pool.map(lambda r: study_row(a.binary, a.knots, a.time_knots, r, tmp), [r for _, r in picked.iterrows()]))
            rows = pd.DataFrame(rows)
            rows.to_csv(out / "fourier_vs_free.csv", index=False, float_format="%.17g")
            jobs = [(d, s) for d in range(1, 9) for s in range(a.starts)]
            sweep = pd.DataFrame(list(pool.map(lambda js: sweep_row(a.binary, js[0], js[1], tmp), jobs)))
            sweep.to_csv(out / "effort_vs_harmonics.csv", index=False, float_format="%.17g")
            free_sweep = run(a.binary, [CASE_FILES["case_a"], "--objective", "effort", "--tf", exact(TF_SWEEP_S), "--knots", str(a.knots)])
            (out / "free_case_a.json").write_text(json.dumps(free_sweep, indent=2) + "\n")
            figures(out, a.binary, a.knots, a.time_knots, rows, sweep, free_sweep, tmp)
    summary = summarise(rows)
    summary.to_csv(out / "summary.csv", index=False, float_format="%.17g")
    (out / "summary.md").write_text(markdown(summary))
    (out / "summary.tex").write_text(latex(summary))
    per_d = sweep.groupby("harmonics").agg(verified=("success", "sum"), starts=("success", "size"))
    per_d["best_effort"] = sweep[sweep.success].groupby("harmonics").effort.min()
    per_d["ratio_to_free"] = per_d.best_effort / free_sweep["objective_value"]
    per_d = per_d.reset_index()
    (out / "effort_vs_harmonics.md").write_text(markdown(per_d))
    (out / "effort_vs_harmonics.tex").write_text(latex(per_d))
    print(f"{out}: data written; README.md is made from it (in results/optimal_control) by"
          " /usr/bin/python3 experiments/readme/readme.py results/optimal_control", file=sys.stderr)



if __name__ == "__main__":
    main()

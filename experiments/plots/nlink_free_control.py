#!/usr/bin/env python3
"""Is it the controller or the arm? Free control on every instance of an n-link run folder.

Owns RUNS_FOLDER/free_control/: free_control.csv, instances.csv, summary.{csv,md,tex} and run.json
(the --jobs and --only of the solving run); its README.md is made from these files by
/usr/bin/python3 experiments/readme/readme.py results/nlink/free_control.
Reads RUNS_FOLDER/runs.csv and RUNS_FOLDER/manifest.json (a folder written by `pendubench run`,
e.g. results/nlink) and never writes outside RUNS_FOLDER/free_control/.

For every instance of the manifest (committed chain cases and seeded random targets), with the torque
of each active joint free (`pendubench optimal`, here through `pendubench.free_control`:
Hermite-Simpson collocation on Ipopt, the interpolated torques re-simulated by CVODES):
  (a) if some run of the folder is a verified success: the minimum effort at the tf of the
      successful Fourier solution with the lowest effort, warm-started from its theta (source
      fourier) and from the straight line (source straight); the Fourier/free effort ratio;
  (b) always: the minimum effort from the straight line at the Fourier family's periods
      tf = 2 pi / w for w at the lower bound, the midpoint and the upper bound of the case's w
      range; where it does not verify, a feasibility solve (objective feasible) at the same tf.
Each instance is then classified: solved by the Fourier family / free control reaches it, no
Fourier run did / free control did not verify either at the tf tried.

Run (from the repository root; one solve per process, --jobs processes):
  PYTHONPATH=build/python nice -n 10 /usr/bin/python3 experiments/plots/nlink_free_control.py \\
      results/nlink --jobs 1 [--knots 100] [--max-knots 1600] [--timeout 600]
      [--periods w_upper,w_mid,w_lower] [--tables-only]
--timeout stops an instance-tf task after that many seconds (recorded as a timeout row, not verified);
--periods limits (b) to some of the three periods;
--tables-only rewrites instances.csv and the summaries from free_control.csv, no solves.
"""
import argparse
import json
import math
import multiprocessing
import sys
import time
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[2]
SOLVED = "solved by the Fourier family"
FREE_ONLY = "free control reaches it, no Fourier run did"
NEITHER = "free control did not verify either at the tf tried"
# The Fourier family's periods tried from the straight line: tf = 2 pi / w at these points of w's range.
W_POINTS = (("w_upper", 1.0), ("w_mid", 0.5), ("w_lower", 0.0))
PERIODS = tuple(label for label, _ in W_POINTS)
TF_FROM_ORDER = {"fourier": 0, "w_upper": 1, "w_mid": 2, "w_lower": 3}
COLUMNS = ["instance", "group", "pattern", "links", "passive", "tf_from", "tf_s", "source", "objective",
           "knots", "max_knots", "timeout_s", "fourier_run", "fourier_optimizer", "success", "marginal", "ipopt_status",
           "ipopt_converged", "max_defect", "intervals", "mesh_agrees", "mesh_difference", "verified_ft",
           "verified_ft_check", "verified_max_err_q", "verified_max_dq", "peak_torque_nm", "effort",
           "fourier_effort", "ratio", "timing_wall_s"]


def pattern_of(links, passive):
    return f"{links} links, passive {'+'.join(str(j) for j in passive)}"


def fourier_best(runs, case, instance, names):
    """The successful Fourier run of (case, instance) with the lowest effort, or None."""
    s = runs[(runs.case == case) & (runs.instance == instance) & (runs.success.astype(bool))]
    if not len(s):
        return None
    r = s.sort_values(["effort", "run"], kind="stable").iloc[0]
    return {"run": int(r["run"]), "optimizer": str(r["optimizer"]), "tf_s": float(r["tf_s"]),
            "effort": float(r["effort"]), "theta": [float(r[n]) for n in names], "successes": len(s)}


def base_job(suite, name, group, links, passive):
    """The fields every solve of one instance shares (name: a suite instance; "" with a case file)."""
    return {"suite": str(suite), "instance": name, "group": group, "links": int(links),
            "passive": "+".join(str(j) for j in passive), "pattern": pattern_of(links, passive)}


SELECTIONS = ("all", "committed", "unsolved", "committed+unsolved")


def selected(selection, instance_number, fourier_successes):
    """Whether an instance takes part: every one, the listed cases (instance 0), those no run of the
    folder solved, or both of the last two."""
    committed, unsolved = instance_number == 0, fourier_successes == 0
    return {"all": True, "committed": committed, "unsolved": unsolved,
            "committed+unsolved": committed or unsolved}[selection]


def plan(runs_folder, selection="all", periods=PERIODS):
    """Every solve the study makes, as picklable dicts, and the per-instance facts of the runs."""
    import pendubench
    from pendubench.analysis import load_runs
    folder = Path(runs_folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    suite = str(REPO / manifest["suite"]["path"])
    runs = load_runs(folder)
    jobs, facts = [], []
    for inst in manifest["resolved_instances"]:
        name = inst["name"]
        case_name = name.split("#")[0]
        case = pendubench.load_instance(suite, name)
        problem = pendubench.SteeringProblem(case)
        names = list(problem.names)
        lower, upper = problem.bounds
        w_lo, w_hi = float(lower[names.index("w")]), float(upper[names.index("w")])
        base = base_job(suite, name, inst["group"], inst["links"], inst["passive"])
        mine = runs[(runs.case == case_name) & (runs.instance == int(inst["instance"]))]
        best = fourier_best(runs, case_name, int(inst["instance"]), names)
        if not selected(selection, int(inst["instance"]), best["successes"] if best else 0):
            continue
        facts.append({**{k: base[k] for k in ("instance", "group", "pattern")}, "runs": len(mine),
                      "fourier_successes": best["successes"] if best else 0,
                      "fourier_run": best["run"] if best else -1,
                      "fourier_optimizer": best["optimizer"] if best else "",
                      "fourier_tf_s": best["tf_s"] if best else math.nan,
                      "fourier_effort": best["effort"] if best else math.nan,
                      "w_lower": w_lo, "w_upper": w_hi})
        if best:
            fb = {"tf_from": "fourier", "tf_s": best["tf_s"], "fourier_run": best["run"],
                  "fourier_optimizer": best["optimizer"], "fourier_effort": best["effort"]}
            jobs.append({**base, **fb, "source": "fourier", "theta": best["theta"], "fallback": False})
            jobs.append({**base, **fb, "source": "straight", "theta": None, "fallback": False})
        for label, at in W_POINTS:
            if label not in periods:
                continue
            w = w_lo + at * (w_hi - w_lo)
            jobs.append({**base, "tf_from": label, "tf_s": 2 * math.pi / w, "fourier_run": -1,
                         "fourier_optimizer": "", "fourier_effort": math.nan, "source": "straight",
                         "theta": None, "fallback": True})
    return jobs, pd.DataFrame(facts)


_CASES = {}


def _case(suite, name):
    import pendubench
    if (suite, name) not in _CASES:
        _CASES[(suite, name)] = pendubench.load_instance(suite, name)
    return _CASES[(suite, name)]


def report_row(job, objective, rep, knots, max_knots, wall_s):
    v = rep["verified"]
    joints = range(1, job["links"] + 1)
    effort = float(rep["effort"])
    ok = bool(rep["success"])
    fe = job["fourier_effort"]
    return {
        "instance": job["instance"], "group": job["group"], "pattern": job["pattern"], "links": job["links"],
        "passive": job["passive"], "tf_from": job["tf_from"], "tf_s": float(job["tf_s"]), "source": job["source"],
        "objective": objective, "knots": knots, "max_knots": max_knots, "fourier_run": job["fourier_run"],
        "fourier_optimizer": job["fourier_optimizer"], "success": ok, "marginal": bool(rep["marginal"]),
        "ipopt_status": rep["ipopt"]["status"], "ipopt_converged": bool(rep["ipopt"]["converged"]),
        "max_defect": float(rep["ipopt"]["max_defect"]), "intervals": int(rep["intervals"]),
        "mesh_agrees": bool(rep["mesh"]["agrees"]), "mesh_difference": float(rep["mesh"]["relative_difference"]),
        "verified_ft": float(v["ft"]), "verified_ft_check": float(v["ft_check"]),
        "verified_max_err_q": max(abs(float(v.get(f"err_q{j}", math.nan))) for j in joints),
        "verified_max_dq": max(abs(float(v.get(f"dq{j}", math.nan))) for j in joints),
        "peak_torque_nm": float(v["peak_torque_nm"]), "effort": effort, "fourier_effort": fe,
        # Only a verified minimum effort bounds the Fourier solution's effort from below.
        "ratio": fe / effort if ok and objective == "effort" and not math.isnan(fe) else math.nan,
        "timing_wall_s": round(wall_s, 1),
    }


def solve(job, knots, max_knots, emit=None):
    """One solve (and its feasibility fallback): the rows of free_control.csv it makes; emit(row), if
    given, receives each row as it is made."""
    import pendubench
    case = _case(job["suite"], job["instance"])
    rows = []
    for objective in objectives_of(job):
        t = time.monotonic()
        rep = pendubench.free_control(case, objective, tf=float(job["tf_s"]), knots=knots, max_knots=max_knots,
                                      start_theta=job["theta"])
        rows.append(report_row(job, objective, rep, knots, max_knots, time.monotonic() - t))
        r = rows[-1]
        print(f"{job['instance']} tf {job['tf_s']:.4g} s ({job['tf_from']}, {job['source']}, {objective}): "
              f"success {r['success']}, ft {r['verified_ft']:.2g}/{r['verified_ft_check']:.2g}, "
              f"effort {r['effort']:.6g}, {r['timing_wall_s']} s", file=sys.stderr, flush=True)
        if emit:
            emit(r)
        if r["success"]:
            break  # a verified minimum effort is feasibility
    return rows


def objectives_of(job):
    return ["effort"] + (["feasible"] if job["fallback"] else [])


def timeout_row(job, objective, knots, max_knots, wall_s):
    """The row of a solve stopped at --timeout: not verified, no figures."""
    nan = math.nan
    return {"instance": job["instance"], "group": job["group"], "pattern": job["pattern"], "links": job["links"],
            "passive": job["passive"], "tf_from": job["tf_from"], "tf_s": float(job["tf_s"]), "source": job["source"],
            "objective": objective, "knots": knots, "max_knots": max_knots, "fourier_run": job["fourier_run"],
            "fourier_optimizer": job["fourier_optimizer"], "success": False, "marginal": False,
            "ipopt_status": "timeout", "ipopt_converged": False, "max_defect": nan, "intervals": -1,
            "mesh_agrees": False, "mesh_difference": nan, "verified_ft": nan, "verified_ft_check": nan,
            "verified_max_err_q": nan, "verified_max_dq": nan, "peak_torque_nm": nan, "effort": nan,
            "fourier_effort": job["fourier_effort"], "ratio": nan, "timing_wall_s": round(wall_s, 1)}


def _child(task, conn):
    job, knots, max_knots = task
    solve(job, knots, max_knots, emit=conn.send)
    conn.send(None)
    conn.close()


def run_all(tasks, jobs, timeout_s):
    """Every task in its own process, at most `jobs` at a time; a task past timeout_s (> 0) is stopped
    and its unfinished solve recorded as a timeout row."""
    ctx = multiprocessing.get_context("fork")
    pending, active, results = list(enumerate(tasks)), {}, {}
    while pending or active:
        while pending and len(active) < max(1, jobs):
            i, task = pending.pop(0)
            recv, send = ctx.Pipe(duplex=False)
            p = ctx.Process(target=_child, args=(task, send))
            p.start()
            send.close()
            active[i] = (p, recv, time.monotonic(), [], time.monotonic())
            results[i] = active[i][3]
        done = []
        for i, (p, recv, start, rows, last) in active.items():
            finished = False
            try:
                while recv.poll(0.2):
                    msg = recv.recv()
                    if msg is None:
                        finished = True
                        break
                    rows.append(msg)
                    active[i] = (p, recv, start, rows, time.monotonic())
            except EOFError:
                finished = True
            job, knots, max_knots = tasks[i]
            if finished:
                p.join()
                if p.exitcode != 0 or (not rows):
                    raise RuntimeError(f"{job['instance']} tf {job['tf_s']}: the solve process exited {p.exitcode}")
                done.append(i)
            elif timeout_s > 0 and time.monotonic() - start > timeout_s:
                p.kill()
                p.join()
                left = objectives_of(job)[len(rows)]
                rows.append(timeout_row(job, left, knots, max_knots, time.monotonic() - active[i][4]))
                print(f"{job['instance']} tf {job['tf_s']:.4g} s ({job['tf_from']}, {job['source']}, {left}): "
                      f"stopped at --timeout {timeout_s:g} s", file=sys.stderr, flush=True)
                done.append(i)
        for i in done:
            del active[i]
    return [results[i] for i in range(len(tasks))]


def sort_rows(df):
    key = df.tf_from.map(TF_FROM_ORDER)
    return (df.assign(_k=key, _o=(df.objective != "effort").astype(int), _s=(df.source != "fourier").astype(int))
            .sort_values(["group", "instance", "_k", "_s", "_o"], kind="stable").drop(columns=["_k", "_o", "_s"])
            .reset_index(drop=True))


def classify(fourier_successes, free_rows):
    """The instance's class from its Fourier successes and its free-control rows (success column)."""
    if fourier_successes > 0:
        return SOLVED
    if len(free_rows) and free_rows.success.astype(bool).any():
        return FREE_ONLY
    return NEITHER


def instances_table(rows, facts):
    out = []
    for _, f in facts.iterrows():
        g = rows[rows.instance == f.instance]
        at_f = g[(g.tf_from == "fourier") & g.success.astype(bool) & (g.objective == "effort")]
        grid = g[g.tf_from != "fourier"]
        best_free = at_f.effort.min() if len(at_f) else math.nan
        warm = at_f[at_f.source == "fourier"]
        out.append({
            "instance": f.instance, "group": f.group, "pattern": f.pattern, "runs": int(f.runs),
            "fourier_successes": int(f.fourier_successes), "fourier_optimizer": f.fourier_optimizer,
            "fourier_tf_s": f.fourier_tf_s, "fourier_effort": f.fourier_effort,
            "free_effort_warm": warm.effort.min() if len(warm) else math.nan,
            "free_effort_best": best_free,
            # The lower bound: the lowest verified free effort at the Fourier tf (either start).
            "ratio": f.fourier_effort / best_free if not math.isnan(best_free) else math.nan,
            "grid_verified": f"{int(grid[grid.objective == 'effort'].success.sum())}/"
                             f"{int((grid.objective == 'effort').sum())}",
            "grid_feasible": f"{int(grid.success.astype(bool).groupby(grid.tf_s).any().sum())}/"
                             f"{grid.tf_s.nunique()}",
            "timeouts": int((g.ipopt_status == "timeout").sum()),
            "class": classify(int(f.fourier_successes), g),
        })
    return pd.DataFrame(out).sort_values(["group", "instance"], kind="stable").reset_index(drop=True)


def summarise(inst):
    out = []
    for group, g in list(inst.groupby("group", sort=True)) + [("all", inst)]:
        r = g.ratio.dropna()
        out.append({
            "group": group, "pattern": g.pattern.iloc[0] if group != "all" else "all",
            "instances": len(g), "solved_by_fourier": int((g["class"] == SOLVED).sum()),
            "free_control_only": int((g["class"] == FREE_ONLY).sum()), "neither": int((g["class"] == NEITHER).sum()),
            "ratios": len(r), "ratio_median": r.median() if len(r) else math.nan,
            "ratio_q1": r.quantile(0.25) if len(r) else math.nan, "ratio_q3": r.quantile(0.75) if len(r) else math.nan,
        })
    return pd.DataFrame(out)


def fmt(v):
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def markdown(df):
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(fmt(v) for v in r) + " |")
    return "\n".join(lines) + "\n"


def latex(df):
    cols = list(df.columns)
    esc = lambda s: str(s).replace("_", "\\_").replace("#", "\\#").replace("%", "\\%")
    lines = ["\\begin{tabular}{ll" + "r" * (len(cols) - 2) + "}", " & ".join(esc(c) for c in cols) + " \\\\", "\\hline"]
    for _, r in df.iterrows():
        lines.append(" & ".join(esc(fmt(v)) for v in r) + " \\\\")
    return "\n".join(lines + ["\\end{tabular}", ""])


def write_tables(out, rows, facts):
    """instances.csv and summary.{csv,md,tex} from the solves' rows and the instances' facts."""
    inst = instances_table(rows, facts)
    inst.to_csv(out / "instances.csv", index=False, float_format="%.17g")
    summary = summarise(inst)
    summary.to_csv(out / "summary.csv", index=False, float_format="%.17g")
    (out / "summary.md").write_text(markdown(summary))
    (out / "summary.tex").write_text(latex(summary))
    return inst, summary


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs_folder", help="a run folder with runs.csv and manifest.json (e.g. results/nlink)")
    ap.add_argument("--jobs", type=int, default=1, help="solves in parallel (processes)")
    ap.add_argument("--knots", type=int, default=100, help="collocation intervals of the first mesh")
    ap.add_argument("--max-knots", type=int, default=1600, help="mesh refinement up to this many intervals")
    ap.add_argument("--timeout", type=float, default=600,
                    help="stop an instance-tf task (its solves) after this many seconds (0: never); recorded as timeout")
    ap.add_argument("--only", choices=SELECTIONS, default="all",
                    help="the instances: all, the committed cases, those no run solved, or both of the last two")
    ap.add_argument("--periods", default=",".join(PERIODS),
                    help="the Fourier family's periods tried from the straight line, comma-separated among "
                         + ", ".join(PERIODS) + " (all three by default)")
    ap.add_argument("--tables-only", action="store_true",
                    help="rewrite instances.csv and the summaries from free_control.csv, no solves")
    a = ap.parse_args(argv)
    periods = tuple(p for p in a.periods.split(",") if p)
    unknown = [p for p in periods if p not in PERIODS]
    if unknown or not periods:
        ap.error(f"--periods: unknown period {', '.join(unknown) or '(none given)'}; allowed: " + ", ".join(PERIODS))
    out = Path(a.runs_folder) / "free_control"
    out.mkdir(parents=True, exist_ok=True)
    jobs, facts = plan(a.runs_folder, a.only, periods)
    if a.tables_only:
        rows = pd.read_csv(out / "free_control.csv", keep_default_na=False, na_values={c: [""] for c in COLUMNS},
                           float_precision="round_trip", dtype={"fourier_optimizer": str, "passive": str})
        for c in ("success", "marginal", "ipopt_converged", "mesh_agrees"):
            rows[c] = rows[c].astype(str).str.lower().eq("true")
    else:
        t = time.monotonic()
        tasks = [(j, a.knots, a.max_knots) for j in jobs]
        results = run_all(tasks, a.jobs, a.timeout)
        rows = [{**r, "timeout_s": a.timeout} for rs in results for r in rs]
        rows = sort_rows(pd.DataFrame(rows, columns=COLUMNS))
        rows.to_csv(out / "free_control.csv", index=False, float_format="%.17g")
        # The options the README's command states that free_control.csv does not hold.
        (out / "run.json").write_text(json.dumps({"jobs": a.jobs, "only": a.only, "periods": list(periods)}, indent=2) + "\n")
        print(f"{len(rows)} solves in {time.monotonic() - t:.0f} s", file=sys.stderr)
    write_tables(out, rows, facts)
    print(f"{out}: data written; README.md is made from it (in results/nlink/free_control) by"
          " /usr/bin/python3 experiments/readme/readme.py results/nlink/free_control", file=sys.stderr)


if __name__ == "__main__":
    main()

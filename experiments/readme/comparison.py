"""Figures of results/comparison/README.md: success counts and expected running time (ERT, rollout
cost) of every optimizer on Cases A and B (cases/, and the scipy adapters' rows from cases_scipy/) and
on the random tip targets (all/), from their summary.csv and manifest.json; the figures the text
quotes from the runs (where failed local runs ended), from results/sensitivity (through its figures
module), from results/portfolio/targets and from results/paper."""
import math
import shlex
from pathlib import Path

import sensitivity as sens  # the figures module of results/sensitivity, beside this one
from common import MissingInput, fmt, read_csv, read_json, table

BOUND_METHODS = ["ceres.lm", "ceres.dogleg", "nlopt.ld_lbfgs"]  # the local least-squares methods
GLOBAL_DF = ["pagmo.de", "pagmo.sade", "pagmo.de1220", "pagmo.cmaes", "pagmo.xnes", "nlopt.gn_direct_l",
             "nlopt.gn_isres", "nlopt.gn_esch"]  # DE variants, CMA-ES, xNES, DIRECT, ISRES, ESCH
CMAES = "pagmo.cmaes"
PAPER_PSO = "pso"
MULTIPLE_SHOOTING = "ipopt.multiple_shooting"
DEFAULT = "portfolio"


def load(folder):
    """((group, label) -> summary row, the labels in the order of the first group)."""
    rows = read_csv(Path(folder) / "summary.csv", ("group", "label", "runs", "successes", "ert_cost"))
    return {(r["group"], r["label"]): r for r in rows}, [r["label"] for r in rows if r["group"] == rows[0]["group"]]


def cell(r):
    if r is None:
        return "-"
    ert = float(r["ert_cost"])
    text = f"{int(r['successes'])}/{int(r['runs'])} ({fmt(ert) if math.isfinite(ert) else '-'})"
    marginal = int(r.get("marginal") or 0)
    return text + (f", {marginal} marginal" if marginal else "")


def on_bound_counts(runs, case, optimizers):
    """label -> [unsuccessful runs, those ending with a free parameter on a bound of the case]."""
    bounds = {"w": case["controller.w"], "A": case["controller.amplitude"], "phi": case["controller.phase"]}
    fixed = set(case.get("controller.fixed", {}))
    counts = {o: [0, 0] for o in optimizers}
    for r in runs:
        if r["label"] not in counts or r["success"] in ("1", "true"):
            continue
        hit = False
        for k, v in r.items():
            kind = "w" if k == "w" else "A" if k[:1] == "A" and k[1:].isdigit() else \
                "phi" if k[:3] == "phi" and k[3:].isdigit() else None
            if kind and v and k not in fixed:
                lo, hi = bounds[kind]
                hit = hit or math.isclose(float(v), lo, abs_tol=1e-9) or math.isclose(float(v), hi, abs_tol=1e-9)
        counts[r["label"]][0] += 1
        counts[r["label"]][1] += hit
    return counts


def sweep(manifest):
    """How many runs a folder holds, and how long its (last) invocation took."""
    runs = manifest["runs"]
    text = f"{runs['completed']} runs"
    if runs.get("this_invocation", runs["completed"]) != runs["completed"]:
        text += (f" (resumed: the last invocation ran {runs['this_invocation']} of them in "
                 f"{manifest['sweep_wall_s']:.0f} s)")
    else:
        text += f" in {manifest['sweep_wall_s']:.0f} s"
    return text + f" (git {str(manifest.get('git_commit', '?'))[:10]})"


def command(manifest):
    """The command a manifest records, as the README writes it (build/ prefix, no --shard 1/1)."""
    words = shlex.split(manifest["command"])
    if "--shard" in words and words[words.index("--shard") + 1] == "1/1":
        i = words.index("--shard")
        words = words[:i] + words[i + 2:]
    return words


def scipy_command(manifest):
    """The pendubench.suite command of scipy/, one --optimizer a line."""
    words = command(manifest)
    if words[:3] != ["python3", "-m", "pendubench.suite"]:
        raise MissingInput("results/comparison/scipy/manifest.json: its command is not python3 -m pendubench.suite")
    lines = ["PYTHONPATH=build/python /usr/bin/python3 -m pendubench.suite " + words[3]]
    rest, i = words[4:], 0
    while i < len(rest):
        if rest[i] == "--optimizer":
            lines.append(f"--optimizer {rest[i + 1]}")
            i += 2
        else:
            break
    lines.append(" ".join(rest[i:]))
    return " \\\n        ".join(lines)


def regenerate(mc, ma, ms):
    suite_c, suite_a = mc["suite"]["path"], ma["suite"]["path"]
    out_c, out_a = "results/comparison/cases", "results/comparison/all"
    lines = [f"build/pendubench run {suite_c} --jobs {mc['jobs']} --out {out_c}", f"build/pendubench report {out_c}",
             f"build/pendubench run {suite_a} --jobs {ma['jobs']} --out {out_a}", f"build/pendubench report {out_a}"]
    if ms is not None:
        text = scipy_command(ms)
        lines += [text, "build/pendubench report results/comparison/scipy",
                  "build/pendubench merge results/comparison/cases results/comparison/scipy --out "
                  "results/comparison/cases_scipy",
                  "build/pendubench report results/comparison/cases_scipy"]
    lines.append("/usr/bin/python3 experiments/readme/readme.py results/comparison")
    return "\n".join("    " + l for l in lines)


def groups_header(mc, ma):
    reps_c, reps_a = mc["repetitions"], ma["repetitions"]
    targets = sum(1 for i in ma.get("resolved_instances", []) if i.get("group") == "targets")
    return ["optimizer", f"Case A, {reps_c} seeds", f"Case B, {reps_c} seeds",
            f"{targets} random tip targets x {reps_a} seeds"]


def paper_pso(root):
    """(successes, runs, budget) of the paper's PSO on Case A in results/paper."""
    rows, _ = load(root / "results" / "paper")
    r = rows.get(("case_a", "paper"))
    if r is None:
        raise MissingInput("results/paper/summary.csv lacks the row (case_a, paper)")
    budget = read_json(root / "results" / "paper" / "manifest.json")["budget"]["max_cost"]
    return int(r["successes"]), int(r["runs"]), budget


def errors(folders):
    """'folder/: label count, ... (message)' for every run with status backend_error."""
    parts = []
    for name, folder in folders:
        by, messages = {}, set()
        for r in read_csv(folder / "runs.csv", ("label", "status", "message")):
            if r["status"] == "backend_error":
                by[r["label"]] = by.get(r["label"], 0) + 1
                messages.add(r["message"])
        if by:
            parts.append(f"{name}: " + ", ".join(f"{l} {n}" for l, n in by.items())
                         + " (" + "; ".join(f"`{m}`" for m in sorted(messages)) + ")")
    return "; ".join(parts) or "none"


def figures(folder):
    folder = Path(folder)
    root = sens.root_of(folder)
    cases, labels = load(folder / "cases")
    broad, _ = load(folder / "all")
    mc, ma = read_json(folder / "cases" / "manifest.json"), read_json(folder / "all" / "manifest.json")
    # An all/ made before portfolio joined comparison.toml lacks its row; results/portfolio/targets ran
    # it on the same 200 runs (suite name, generator, seeds and instances), so its row fills that cell.
    portfolio_targets = root / "results" / "portfolio" / "targets"
    filled = ("targets", DEFAULT) not in broad and (portfolio_targets / "summary.csv").is_file()
    if filled:
        broad.update({k: v for k, v in load(portfolio_targets)[0].items() if k == ("targets", DEFAULT)})
    # The scipy optimizers (python3 -m pendubench.suite) as rows of their own: from the merged report
    # cases_scipy/ (which summarises scipy/'s runs unchanged).
    scipy = folder / "scipy"
    ms = read_json(scipy / "manifest.json") if (scipy / "manifest.json").is_file() else None
    if (folder / "cases_scipy" / "summary.csv").is_file():
        merged_rows, merged_labels = load(folder / "cases_scipy")
        scipy_labels = [l for l in merged_labels if l.startswith("scipy.")]
        cases.update({k: v for k, v in merged_rows.items() if k[1] in scipy_labels})
        labels = labels + scipy_labels
    regen = regenerate(mc, ma, ms)

    def shown(label):  # a seed-independent method ran once per instance (summary.csv says so)
        row = cases.get(("case_a", label)) or broad.get(("targets", label)) or {}
        return label + (" (1 run per instance)" if row.get("seed_independent") == "1" else "")

    header = groups_header(mc, ma)
    results = table(header, [[shown(l), cell(cases.get(("case_a", l))), cell(cases.get(("case_b", l))),
                              cell(broad.get(("targets", l)))] for l in labels])

    # The settings: budget, eps0 and the bounds of the cases (the case files cases/ ran).
    base = sens.setting(root, folder / "cases")
    case_a = base["cases"]["case_a"][1]
    runs = read_csv(folder / "cases" / "runs.csv", ("label", "group", "success", "eps0", "w"))
    eps0 = sorted({float(r["eps0"]) for r in runs})
    if len(eps0) != 1:
        raise MissingInput("results/comparison/cases/runs.csv: its runs do not share one eps0")
    bound = on_bound_counts([r for r in runs if r["group"] in ("case_a", "case_b")], case_a, BOUND_METHODS)
    w_lo = case_a["controller.w"][0]
    cmaes_failed = [r for r in runs if r["label"] == CMAES and r["group"] == "case_a" and r["success"] != "1"]
    cmaes_on_w = sum(math.isclose(float(r["w"]), w_lo, abs_tol=1e-9) for r in cmaes_failed)

    # results/sensitivity: its changes, rankings and tau.
    st = sens.Study(root / "results" / "sensitivity")
    names = st.names
    r80 = st.largest_budget()
    rank80 = st.rank[r80]
    most_runs = max(int(x["runs"]) for x in rank80)
    tau = {r["change"]: r for r in st.rows}
    w1 = next((n for n in names if any(k == "controller.w" for k, _, _ in st.diffs[n])), None)
    periodic = next((n for n in names if any(k == "controller.phases" for k, _, _ in st.diffs[n])), None)
    missed = [f"{n}: {st.s_of(n, DEFAULT)} of {st.runs_of(n, DEFAULT)}" for n in names
              if st.s_of(n, DEFAULT) < st.runs_of(n, DEFAULT)]
    ends = {r["change"]: r for r in read_csv(st.folder / "bound_endings.csv",
                                             ("change", "failed_runs", "phase_on_bound", "amplitude_on_bound"))}

    def ends_text(n):
        e = ends[n]
        return (f"{e['amplitude_on_bound']} of {e['failed_runs']} on an amplitude bound, {e['phase_on_bound']} "
                "on a phase bound")

    total_base = sum(r["success"] == "1" for r in runs)
    total_periodic = sum(s for _, s, _ in st.succ[periodic].values())
    cmaes_w1 = st.succ[w1][CMAES]

    # The portfolio's cells, the paper's PSO, the derivative-free global methods.
    p_cases = [cases.get((g, DEFAULT)) for g in ("case_a", "case_b")]
    p_targets = broad.get(("targets", DEFAULT))
    pso_s, pso_n, pso_budget = paper_pso(root)
    pso_a = cases[("case_a", PAPER_PSO)]
    df = [cases[("case_a", l)] for l in GLOBAL_DF if ("case_a", l) in cases]
    # The seed-independent methods with a cell in every column (the scipy one has no random targets).
    si = [l for l in labels
          if (cases.get(("case_a", l)) or {}).get("seed_independent") == "1" and ("targets", l) in broad]
    si_counts = sorted({(int(cases[("case_a", l)]["runs"]), int(cases[("case_b", l)]["runs"]),
                         int(broad[("targets", l)]["runs"])) for l in si})
    a, b, t = si_counts[0] if len(si_counts) == 1 else (None, None, None)

    scipy_text = ""
    if ms is not None:
        scipy_text = (f"`scipy/`: the scipy.optimize adapters (python/pendubench/scipy_optimizers.py) with the same "
                      f"budget and seed rule: {sweep(ms)}. scipy.shgo is shipped but left out here for its cost, most "
                      "of it in shgo's own Python.\n")
        if mc["suite"]["sha256"] != ms["suite"]["sha256"]:
            scipy_text += ("`scipy/` ran an earlier version of the suite file (before `portfolio` joined it), so "
                           "`merge` refuses to combine it with `cases/` and `cases_scipy/` is the earlier merge; the "
                           "scipy rows below come from that merge (the scipy runs unchanged), the other rows from "
                           "`cases/`.\n")
    return {
        "budget": sens.count(mc["budget"]["max_cost"]),
        "eps0": sens.number(eps0[0]),
        "regenerate": regen,
        "sweeps": f"`cases/`: {sweep(mc)}; `all/`: {sweep(ma)}",
        "scipy": scipy_text,
        "filled": ("; portfolio's random-target cell from results/portfolio/targets, the same "
                   f"{p_targets['runs']} runs" if filled else ""),
        "results_table": results,
        "portfolio_cases": f"{sum(int(r['successes']) for r in p_cases)} of {sum(int(r['runs']) for r in p_cases)}",
        "portfolio_targets": f"{p_targets['successes']} of {p_targets['runs']}",
        "portfolio_first": sum(sens.rank_of(st.rank[n], DEFAULT) == 1 for n in names),
        "changes": len(names),
        "change_list": "; ".join(sens.short_change(st.diffs[n]) for n in names),
        "portfolio_missed": ("it solves every run under each" if not missed else
                             "where it misses runs, " + "; ".join(missed)),
        "budget_80000": sens.count(st.var[r80]["budget"]),
        "top_80000": ", ".join(x["label"] + (f" ({x['runs']} runs)" if int(x["runs"]) < most_runs else "")
                               for x in rank80[:5]),
        "ranking_80000": f"ranking_{r80}.csv",
        "tau_80000": f"{float(tau[r80]['kendall_tau_b']):.2f} [{float(tau[r80]['lo95']):.2f}, "
                     f"{float(tau[r80]['hi95']):.2f}]",
        "floor": f"[{float(st.base_row['lo95']):.2f}, {float(st.base_row['hi95']):.2f}]",
        "ms_base": st.base_rank[MULTIPLE_SHOOTING],
        "ms_w1": sens.rank_of(st.rank[w1], MULTIPLE_SHOOTING),
        "w1_short": sens.short_change(st.diffs[w1]),
        "ms_80000": sens.rank_of(rank80, MULTIPLE_SHOOTING),
        "paper_pso": f"{pso_s}/{pso_n} on Case A at {sens.count(pso_budget)}",
        "pso_median_ft": fmt(float(pso_a["verified_ft_median"]), 2),
        "df_ft": f"{fmt(min(float(r['verified_ft_q1']) for r in df), 2)} and "
                 f"{fmt(max(float(r['verified_ft_q3']) for r in df), 2)}",
        "df_median_ft": f"{fmt(min(float(r['verified_ft_median']) for r in df), 2)} to "
                        f"{fmt(max(float(r['verified_ft_median']) for r in df), 2)}",
        "cmaes_on_w": f"{cmaes_on_w} of its {len(cmaes_failed)} failed Case A runs",
        "w_lo": sens.number(w_lo),
        "tf_max": fmt(2 * math.pi / w_lo),
        "cmaes_w1": f"{cmaes_w1[0]} -> {cmaes_w1[1]} successes of {cmaes_w1[2]}",
        "bound_text": ", ".join(f"{bound[o][1]} of {bound[o][0]} for {o}" for o in BOUND_METHODS),
        "phase_bounds": sens.value(case_a["controller.phase"]),
        "total_base": total_base,
        "total_periodic": total_periodic,
        "periodic_ends": ends_text(periodic),
        "base_ends": ends_text("base"),
        "seed_independent_runs": (f"{a} run on Case A, {b} on Case B, {t} on the random targets" if a is not None
                                  else "see the table"),
        "errors": errors([("`cases/`", folder / "cases"), ("`all/`", folder / "all")]
                         + ([("`scipy/`", scipy)] if ms is not None else [])),
    }

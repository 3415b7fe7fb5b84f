"""Figures of results/optimal_control/README.md: the free-control minimum effort and minimum time
against the verified Fourier solutions (summary.csv, fourier_vs_free.csv), the regularisation of the
minimum time, and the best Fourier effort against D beside the free-control minimum
(effort_vs_harmonics.md, free_case_a.json); the command's options come from run.json."""
import math

from common import MissingInput, read_csv, read_json, read_text, rel

OPTIONS = ("jobs", "per_case", "per_target", "targets", "knots", "time_knots", "starts", "sweep_budget")
# The figures a run makes, in the order the README lists them (any other PNG of figures/ follows).
FIGURE_ORDER = ("torque_profiles.png", "effort_vs_harmonics.png")


def column_max(rows, column):
    """The largest finite value of a column (pandas' max: empty cells and NaN skipped)."""
    values = [float(r[column]) for r in rows if r[column] not in ("", "nan", "NaN")]
    values = [v for v in values if not math.isnan(v)]
    return max(values) if values else math.nan


def options(folder):
    run = read_json(folder / "run.json")
    missing = [k for k in OPTIONS if k not in run]
    if missing:
        raise MissingInput(f"{rel(folder / 'run.json')} lacks {', '.join(missing)}")
    return run


def figure_files(folder):
    found = sorted(p.name for p in (folder / "figures").glob("*.png"))
    ordered = [n for n in FIGURE_ORDER if n in found] + [n for n in found if n not in FIGURE_ORDER]
    return "".join(f", `figures/{n}`" for n in ordered)


def cvodes_verified(rows, objective):
    """How many free optima of `objective` reached eps0 in the CVODES check (both figures), mesh
    agreement aside: fourier_vs_free.csv's {objective}_success."""
    return sum(str(r[f"{objective}_success"]).lower() == "true" for r in rows)


def figures(folder):
    run = options(folder)
    summary = {r["group"]: r for r in read_csv(folder / "summary.csv", (
        "group", "solutions", "effort_verified", "effort_ratio_median", "effort_ratio_q1", "effort_ratio_q3",
        "effort_ratio_min", "time_verified", "time_ratio_median", "time_ratio_q1", "time_ratio_q3",
        "time_ratio_min", "time_peak_over_bound_median"))}
    if "all" not in summary:
        raise MissingInput(f"{rel(folder / 'summary.csv')} lacks the row of group all")
    al = {k: float(v) for k, v in summary["all"].items() if k != "group"}
    rows = read_csv(folder / "fourier_vs_free.csv",
                    ("time_regularisation_cost", "time_sign_changes", "time_mesh_difference", "effort_success",
                     "time_success"))
    free = read_json(folder / "free_case_a.json")
    tf = float(free["tf_s"])
    return {
        **{k: run[k] for k in OPTIONS if k != "sweep_budget"},
        "sweep_budget": f"{int(run['sweep_budget']):,}".replace(",", " "),
        "solutions": int(al["solutions"]),
        "regularisation_cost_percent": f"{100 * column_max(rows, 'time_regularisation_cost'):.2g}",
        "sign_changes": int(column_max(rows, "time_sign_changes")),
        "time_mesh_difference": f"{column_max(rows, 'time_mesh_difference'):.2g}",
        "peak_over_bound": f"{al['time_peak_over_bound_median']:.3g}",
        "effort_headline": (f"**{al['effort_ratio_median']:.3g}** (quartiles {al['effort_ratio_q1']:.3g}-"
                            f"{al['effort_ratio_q3']:.3g}, smallest {al['effort_ratio_min']:.3g}; "
                            f"{int(al['effort_verified'])}/{int(al['solutions'])} free optima counted, "
                            f"{cvodes_verified(rows, 'effort')}/{len(rows)} verified by CVODES)"),
        "time_headline": (f"**{al['time_ratio_median']:.3g}** (quartiles {al['time_ratio_q1']:.3g}-"
                          f"{al['time_ratio_q3']:.3g}, smallest {al['time_ratio_min']:.3g}; "
                          f"{int(al['time_verified'])}/{int(al['solutions'])} counted, "
                          f"{cvodes_verified(rows, 'time')}/{len(rows)} verified by CVODES; a verified optimum "
                          "whose N and 2N meshes differ by more than 1% is not counted)"),
        "per_group": read_text(folder / "summary.md").strip(),
        "sweep_w": f"{2 * math.pi / tf:.3g}",
        "sweep_tf_s": f"{tf:.4f}",
        "free_effort": f"{free['objective_value']:.6g}",
        "free_verified_ft": f"{free['verified']['ft']:.2g}",
        "free_mesh_difference": f"{free['mesh']['relative_difference']:.2g}",
        "effort_vs_harmonics": read_text(folder / "effort_vs_harmonics.md").strip(),
        "figure_files": figure_files(folder),
    }

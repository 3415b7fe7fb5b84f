"""Figures of results/nlink/free_control/README.md: free control on the n-link instances, per pattern
(summary.md, summary.csv), per instance (instances.csv) and per solve (free_control.csv); the
command's --jobs and --only come from run.json, its other options from free_control.csv's columns,
and the run folder it names is the folder's parent."""
import math

from common import MissingInput, read_csv, read_json, read_text, rel, table

SOLVED = "solved by the Fourier family"  # the classes of instances.csv (experiments/plots/nlink_free_control.py)
SELECTIONS = {"committed": "the committed cases", "unsolved": "those no run of the folder solved",
              "committed+unsolved": "the committed cases and those no run of the folder solved"}
INSTANCE_COLUMNS = ["instance", "pattern", "fourier_successes", "fourier_effort", "free_effort_warm",
                    "free_effort_best", "ratio", "grid_verified", "grid_feasible", "timeouts", "class"]
SOLVE_COLUMNS = ["instance", "tf_from", "tf_s", "source", "objective", "success", "intervals",
                 "verified_ft", "verified_ft_check", "effort", "ratio"]
FLOATS = {"fourier_effort", "free_effort_warm", "free_effort_best", "ratio", "tf_s", "verified_ft",
          "verified_ft_check", "effort", "ratio_median", "ratio_q1", "ratio_q3"}


def num(cell):
    """A float cell of the CSV files (empty: NaN, as the script writes a missing figure)."""
    return float(cell) if cell not in ("", "nan", "NaN") else math.nan


def fmt4(cell):
    """A figure as the script's summaries write it: 4 significant digits, '-' for NaN."""
    v = num(cell)
    return "-" if math.isnan(v) else f"{v:.4g}"


def cells(row, columns):
    return [fmt4(row[c]) if c in FLOATS else row[c] for c in columns]


def verified(row):
    return row["success"] == "True"


def inferred_selection(instances):
    """The --only of a free_control/ without run.json, as its instances show it (a name with '#' is
    a generated instance; fourier_successes 0: no run solved it)."""
    committed = ["#" not in r["instance"] for r in instances]
    unsolved = [int(r["fourier_successes"]) == 0 for r in instances]
    if all(committed):
        return "committed"
    if all(unsolved):
        return "unsolved"
    if all(c or u for c, u in zip(committed, unsolved)):
        return "committed+unsolved"
    return "all"


def command(folder, rows, instances):
    """The data command (its options from run.json and free_control.csv), the selection's sentence and
    where the two options of run.json came from. A free_control/ written before the script wrote
    run.json has its --only inferred and its --jobs left out (the command then solves one at a time)."""
    path = folder / "run.json"
    run = read_json(path) if path.is_file() else {"only": inferred_selection(instances)}
    only = run.get("only", "all")
    if only != "all" and only not in SELECTIONS:
        raise MissingInput(f"{rel(path)}: only is {only!r}, not one of all, " + ", ".join(SELECTIONS))
    first = rows[0]
    runs_folder = rel(folder.parent)
    options = ([f"--jobs {run['jobs']}"] if "jobs" in run else []) + [
        f"--knots {int(first['knots'])}", f"--max-knots {int(first['max_knots'])}",
        f"--timeout {float(first['timeout_s']):g}"] + ([f"--only {only}"] if only != "all" else [])
    line = ("PYTHONPATH=build/python nice -n 10 /usr/bin/python3 experiments/plots/nlink_free_control.py "
            f"{runs_folder} " + " ".join(options))
    which = (f"For every instance of `{runs_folder}/manifest.json`" if only == "all" else
             f"For the instances of `{runs_folder}/manifest.json` selected by `--only {only}` ({SELECTIONS[only]})")
    source = ("run.json (the command's --jobs and --only)" if path.is_file() else
              "the instances it lists (no run.json: --only as they show it, --jobs not recorded)")
    return line, which, source


def notes(rows, instances):
    """The paragraphs on timed-out solves and on Fourier-solved instances no free solve verified."""
    out = []
    stopped = [r for r in rows if r["ipopt_status"] == "timeout"]
    if stopped:
        out.append("Stopped at the timeout (no verdict; counted as not verified): " + ", ".join(
            f"{r['instance']} at tf {num(r['tf_s']):.4g} s ({r['tf_from']}, {r['objective']})" for r in stopped) + ".")
    reached = {r["instance"] for r in rows if verified(r)}
    odd = [r["instance"] for r in instances if r["class"] == SOLVED and r["instance"] not in reached]
    if odd:
        out.append(f"Solved by the Fourier family but no free solve verified: {', '.join(odd)}.")
    return "".join(p + "\n\n" for p in out)


def figures(folder):
    rows = read_csv(folder / "free_control.csv", SOLVE_COLUMNS + ["knots", "max_knots", "timeout_s",
                                                                  "ipopt_status", "timing_wall_s"])
    if not rows:
        raise MissingInput(f"{rel(folder / 'free_control.csv')} has no solve")
    instances = read_csv(folder / "instances.csv", INSTANCE_COLUMNS)
    summary = {r["group"]: r for r in read_csv(folder / "summary.csv", (
        "group", "instances", "solved_by_fourier", "free_control_only", "neither", "ratios",
        "ratio_median", "ratio_q1", "ratio_q3"))}
    if "all" not in summary:
        raise MissingInput(f"{rel(folder / 'summary.csv')} lacks the row of group all")
    al = summary["all"]
    line, which, options_from = command(folder, rows, instances)
    grid = [r for r in rows if r["tf_from"] != "fourier" and r["objective"] == "effort"]
    wall = [num(r["timing_wall_s"]) for r in rows]
    return {
        "command": line,
        "readme_folder": rel(folder),
        "selection": which,
        "options_from": options_from,
        "run_json_file": ", `run.json` (the command's --jobs and --only)" if (folder / "run.json").is_file() else "",
        "knots": int(rows[0]["knots"]),
        "max_knots": int(rows[0]["max_knots"]),
        "timeout": f"{float(rows[0]['timeout_s']):g}",
        "per_pattern": read_text(folder / "summary.md").strip(),
        "over_all": (f"Over all {al['instances']} instances: {al['solved_by_fourier']} solved by the Fourier family, "
                     f"{al['free_control_only']} reached by free control only, {al['neither']} by neither; median "
                     f"Fourier/free effort ratio {fmt4(al['ratio_median'])} (quartiles {fmt4(al['ratio_q1'])}-"
                     f"{fmt4(al['ratio_q3'])}, {al['ratios']} ratios). Grid effort optima verified: "
                     f"{sum(map(verified, grid))}/{len(grid)}."),
        "notes": notes(rows, instances),
        "per_instance": table(INSTANCE_COLUMNS, [cells(r, INSTANCE_COLUMNS) for r in instances]),
        "per_solve": table(SOLVE_COLUMNS, [cells(r, SOLVE_COLUMNS) for r in rows]),
        "wall_total_s": f"{math.fsum(wall):.0f}",
        "wall_longest_s": f"{max(wall):.1f}",
    }

"""Figures of results/paper/README.md: the paper's claims for Cases A, B and C against ours, from the
files `pendubench paper` writes: manifest.json (build, suite, command), runs.csv (the seeds),
settings.csv (per case and PSO setting), case_a_printed.csv and case_a_theta.csv (the printed
solution replayed and refined, the PSO solutions nearest it), case_c.csv and case_c_gain_sweep.csv
(the closed loop with the disturbance observer), trajectories/ (their spacing and horizon) and
job.csv (the job's wall time; a folder without it states its suite's time only). Every figure is
quoted as its file writes it."""
import re
from decimal import Decimal

from common import MissingInput, read_csv, read_json, read_toml, rel, run_case_files, table

PAPER = "paper"  # the suite's variant with the paper's PSO settings
SETTINGS = ("case", "setting", "budget", "success", "rollouts to eps0", "wall s to eps0", "verified ft",
            "tf s (min/med/max)", "peak torque N m (min/med/max)")
PRINTED = ("controller", "integrator", "q1(tf) rad", "q2(tf) rad", "dq1(tf) rad/s", "dq2(tf) rad/s", "E(tf) J",
           "ft", "tf s", "peak torque N m", "distance to printed", "rollout cost")
CASE_C = ("controller", "observer", "gain c", "gain from", "q1(horizon) rad", "q2(horizon) rad",
          "dq1(horizon) rad/s", "dq2(horizon) rad/s", "max angle error after tf rad")
SWEEP = ("controller", "gain c", "max angle error after tf rad", "angle error at horizon rad")


def as_table(rows, columns):
    return table(list(columns), [[r[c] for c in columns] for r in rows])


def one(rows, what, where, test):
    found = [r for r in rows if test(r)]
    if len(found) != 1:
        raise MissingInput(f"{where} has {len(found)} rows of {what}, not one")
    return found[0]


def variants(manifest):
    """The paper's variant and the sweep's, as the manifest lists them."""
    vs = manifest.get("variants", [])
    paper = [v for v in vs if v["label"] == PAPER]
    if not paper:
        raise MissingInput(f"results/paper/manifest.json lists no variant labelled {PAPER}")
    return paper[0], [v for v in vs if v["label"] != PAPER]


def seeds_text(runs):
    """'30 runs (seeds 1..30)' per case with the paper's settings, from runs.csv."""
    per_case = {}
    for r in runs:
        if r["label"] == PAPER:
            per_case.setdefault(r["case"], []).append(int(r["seed"]))
    counts = {len(s) for s in per_case.values()}
    seeds = {(min(s), max(s)) for s in per_case.values()}
    if len(counts) != 1 or len(seeds) != 1:
        raise MissingInput("results/paper/runs.csv: the paper's cases do not have the same seeds")
    (lo, hi), = seeds
    return f"{counts.pop()} runs (seeds {lo}..{hi})"


def eps0(runs):
    values = {r["eps0"] for r in runs}
    if len(values) != 1:
        raise MissingInput(f"results/paper/runs.csv: the runs have {len(values)} values of eps0, not one")
    return values.pop()


def success(row):
    """(successes, runs) of a settings.csv row ('2/30' or '2/30 (1 marginal)')."""
    k, n = re.match(r"(\d+)/(\d+)", row["success"]).groups()
    return int(k), int(n)


def pso_rows(setting, figure):
    """The PSO rows of a case's 'paper | ours' table, from its settings.csv row; `figure` is Fig. 2 or 3."""
    k, n = success(setting)
    cost = f"{setting['rollouts to eps0']} rollouts, {setting['wall s to eps0']} s" if k else "-"
    return (f"| PSO success at eps0 | not reported | {k}/{n} runs within {setting['budget']} rollouts; "
            f"verified ft median [quartiles] {setting['verified ft']} |\n"
            f"| cost to eps0 | not reported | {cost} |\n"
            f"| peak torque | {figure} | "
            + (f"{setting['peak torque N m (min/med/max)']} N m among solutions" if k else "-"))


def case_a_rows(setting, printed, theta, target):
    where = "results/paper/case_a_printed.csv"

    def row(what, test):
        return one(printed, what, where, test)

    fast = printed[0]
    cvodes = row("the printed solution by cvodes",
                 lambda r: r["controller"] == "printed (eq. 24)" and r["integrator"] == "cvodes")
    refined = row("the printed solution refined", lambda r: r["controller"] == "printed, refined by LM")
    nearest = row("the nearest PSO run", lambda r: r["controller"].startswith("nearest PSO "))
    best = row("the best PSO run", lambda r: r["controller"].startswith("best PSO run ("))
    polished = row("the best PSO run refined", lambda r: r["controller"] == "best PSO run, refined by LM")
    w = one(theta, "the printed solution", "results/paper/case_a_theta.csv",
            lambda r: r["controller"] == "printed (eq. 24)")["w"]
    # The errors q(tf) - qd, exact in the decimals the file gives q(tf) with.
    errors = ", ".join(str(Decimal(cvodes[f"q{j + 1}(tf) rad"]) - Decimal(repr(target[j]))) for j in range(2))
    k, _ = success(setting)
    found = f"solutions found: {setting['tf s (min/med/max)']} s (min/median/max)" if k else "no run reached eps0"
    more = polished["rollout cost"].split(" + ")[-1]
    return "\n".join([
        f"| control time tf | about 1.4 s (2 pi / {float(w):g} = {fast['tf s']} s) | {found}; "
        f"best run {best['tf s']} s |",
        f"| printed solution (eq. 24) | meets the target | CVODES: ft {cvodes['ft']}, errors {errors} rad "
        f"({fast['integrator']}: ft {fast['ft']}): rounded to two decimals, it misses eps0 |",
        pso_rows(setting, "Fig. 2") + f"; printed {cvodes['peak torque N m']} N m |",
        f"| nearest exact solution to eq. 24 | - | LM from eq. 24: ft {refined['ft']} at distance "
        f"{refined['distance to printed']} (cost {refined['rollout cost']} rollouts); nearest PSO "
        f"{nearest['controller'].split()[2]}: distance {nearest['distance to printed']} |",
        f"| best PSO run polished by LM | - | ft {best['ft']} -> {polished['ft']} ({more} more rollouts) |",
    ])


def case_b_rows(setting):
    k, _ = success(setting)
    tf = f"{setting['tf s (min/med/max)']} s (min/median/max among solutions)" if k else "-"
    return "\n".join([
        "| speed | faster than the nilpotent-approximation method of its reference [8] (its time is cut from our "
        f"copy) | tf {tf}; the comparison cannot be quantified without the cut numbers |",
        pso_rows(setting, "Fig. 3") + " |",
    ])


def case_c_rows(rows):
    """Per controller: the largest angle error after tf off and on, the gain and where it came from."""
    lines = []
    for name in dict.fromkeys(r["controller"] for r in rows):
        by = {r["observer"]: r for r in rows if r["controller"] == name}
        if set(by) != {"no disturbance, off", "off", "on"}:
            raise MissingInput(f"results/paper/case_c.csv: {name} lacks a row of observer off, on or undisturbed")
        on, err = by["on"], "max angle error after tf rad"
        rule = re.match(r"rule c = (\S+) a3", on["gain from"])
        source = on["gain from"] + (f", margin {rule.group(1)}" if rule else "")
        lines.append(f"| {name} | diverges without the observer (Fig. 4), converges with it (Fig. 5); gain cut | "
                     f"largest angle error after tf: {by['off'][err]} rad off, {on[err]} rad on with c = "
                     f"{on['gain c']} ({source}); undisturbed {by['no disturbance, off'][err]} rad |")
    return "\n".join(lines)


def trajectory_times(folder):
    """The trajectories' sample spacing (Case A's PSO file) and Case C's horizon (its last sample)."""
    a = read_csv(folder / "trajectories" / "case_a_pso.csv", ("t_s",))
    c = read_csv(folder / "trajectories" / "case_c_printed_off.csv", ("t_s",))
    if len(a) < 2 or not c:
        raise MissingInput("results/paper/trajectories: case_a_pso.csv or case_c_printed_off.csv has no samples")
    return float(a[1]["t_s"]) - float(a[0]["t_s"]), float(c[-1]["t_s"])


def job_time(folder, manifest):
    sweep = f"{manifest['sweep_wall_s']:.0f}"
    path = folder / "job.csv"
    if not path.is_file():
        return f"The suite's runs took {sweep} s (manifest.json)."
    wall = float(read_csv(path, ("wall_s",))[0]["wall_s"])
    return f"This job took {wall:.0f} s (job.csv), its suite's runs {sweep} s (manifest.json)."


def case_files(folder, manifest):
    """Cases A, B and C's files: A and B those the runs were made from (manifest.json), C beside A."""
    files = {path.stem: path for path in run_case_files(manifest)}
    if "case_a" not in files or "case_b" not in files:
        raise MissingInput(f"{rel(folder / 'manifest.json')}: case_files names no case_a.toml and case_b.toml")
    files["case_c"] = files["case_a"].parent / "case_c.toml"
    return files


def assumptions(path):
    """'TITLE. Assumptions (from FILE):' and the case file's notes, one per line."""
    case = read_toml(path)
    return (f"{case['title']}. Assumptions (from `{rel(path)}`):\n\n"
            + "\n".join(f"- {note}" for note in case["notes"]))


def figures(folder):
    manifest = read_json(folder / "manifest.json")
    runs = read_csv(folder / "runs.csv", ("case", "label", "seed", "eps0"))
    settings = read_csv(folder / "settings.csv", SETTINGS)
    printed = read_csv(folder / "case_a_printed.csv", PRINTED)
    theta = read_csv(folder / "case_a_theta.csv", ("controller", "w"))
    case_c = read_csv(folder / "case_c.csv", CASE_C)
    sweep = read_csv(folder / "case_c_gain_sweep.csv", SWEEP)
    paper, others = variants(manifest)
    targets = {i["name"]: i["target_q"] for i in manifest.get("resolved_instances", [])}
    if "case_a" not in targets:
        raise MissingInput("results/paper/manifest.json resolves no case_a")
    dt, horizon = trajectory_times(folder)
    cases = case_files(folder, manifest)
    build = manifest["build"]

    def paper_setting(case):
        return one(settings, f"{case} with the paper's settings", "results/paper/settings.csv",
                   lambda r: r["case"] == case and r["setting"].split(":")[0] == PAPER)

    return {
        "case_a_assumptions": assumptions(cases["case_a"]),
        "case_b_assumptions": assumptions(cases["case_b"]),
        "case_c_assumptions": assumptions(cases["case_c"]),
        "build": f"{build['version']}, {build['compiler']}, {build['build_type']}",
        "command": manifest["command"],
        "suite": manifest["suite"]["path"],
        "suite_sha256": manifest["suite"]["sha256"],
        "paper_runs": seeds_text(runs),
        "budget": paper.get("max_cost", manifest["budget"]["max_cost"]),
        "sweep_seeds": others[0]["repetitions"] if others else 0,
        "eps0": eps0(runs),
        "fast_integrator": printed[0]["integrator"],
        "threads": manifest["jobs"],
        "job_time": job_time(folder, manifest),
        "sample_dt_s": f"{dt:g}",
        "case_a_rows": case_a_rows(paper_setting("case_a"), printed, theta, targets["case_a"]),
        "case_a_printed": as_table(printed, PRINTED),
        "case_a_theta": as_table(theta, list(theta[0].keys())),
        "case_b_rows": case_b_rows(paper_setting("case_b")),
        "settings": as_table(settings, SETTINGS),
        "case_c_rows": case_c_rows(case_c),
        "case_c": as_table(case_c, CASE_C),
        "horizon_s": f"{horizon:g}",
        "case_c_gain_sweep": as_table(sweep, SWEEP),
    }

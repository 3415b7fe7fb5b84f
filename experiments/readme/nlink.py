"""Figures of results/nlink/README.md: how often the default (portfolio) and the leading methods of
results/comparison steer planar arms with any passive joint, with 95% intervals, per passive
pattern and per number of links; the random targets the default missed, with free control's
verdict where free_control/ has one; every other optimizer's first look; the fitness timings."""
from common import MissingInput, fmt, median, rate, read_csv, read_json, read_text, run_case_files, table

PATTERNS = [  # (group, links, label for the tables)
    ("three_link_passive_last", 3, "3 links, joint 3 passive"),
    ("three_link_passive_middle", 3, "3 links, joint 2 passive"),
    ("three_link_passive_first", 3, "3 links, joint 1 passive"),
    ("four_link_passive_third", 4, "4 links, joint 3 passive"),
]
DEFAULT = "portfolio"
CAP = 50000  # the rollout budget the default is held to (success by this cost is read off each run)


def ok(r):
    return r["success"] == "1"


def ok_by_cap(r):
    return ok(r) and float(r["cost"]) <= CAP


def marginal(r):
    return r["status"] == "marginal" or r.get("marginal", "0") == "1"


def committed(r):
    return r["instance"] == "0"


def budget_text(manifest, runs):
    per_parameter = manifest.get("budget", {}).get("max_cost_per_parameter")
    if not per_parameter:
        return f"{manifest.get('budget', {}).get('max_cost', '?')} rollouts"
    by_links = {n: int(r["dimension"]) for r in runs for g, n, _ in PATTERNS if r["group"] == g}
    return (f"{per_parameter} rollouts per free parameter ("
            + ", ".join(f"{per_parameter * d} on {n} links ({d} parameters)" for n, d in sorted(by_links.items()))
            + ")")


def default_tables(runs):
    d = [r for r in runs if r["label"] == DEFAULT]
    rows = []
    for g, _, name in PATTERNS:
        rs = [r for r in d if r["group"] == g]
        c, t = [r for r in rs if committed(r)], [r for r in rs if not committed(r)]
        rows.append([name, rate(sum(map(ok, c)), len(c)), rate(sum(map(ok, t)), len(t)),
                     rate(sum(map(ok, rs)), len(rs)), rate(sum(map(ok_by_cap, rs)), len(rs)),
                     fmt(median([float(r["wall_s"]) for r in rs])),
                     fmt(median([float(r["cost"]) for r in rs if ok(r)]))])
    by_pattern = table(["pattern", "committed case", "random targets", "all", "all, by 50 000 rollouts",
                        "median wall s", "median cost of a success"], rows)
    lines = []
    for n in sorted({n for _, n, _ in PATTERNS}):
        rs = [r for r in d if any(r["group"] == g for g, k, _ in PATTERNS if k == n)]
        lines.append(f"- {n} links: {rate(sum(map(ok, rs)), len(rs))} at the run's budget, "
                     f"{rate(sum(map(ok_by_cap, rs)), len(rs))} by {CAP} rollouts; median wall "
                     f"{fmt(median([float(r['wall_s']) for r in rs]))} s per run.")
    return by_pattern, "\n".join(lines)


def missed_targets(runs, classes):
    missed = [r for r in runs if r["label"] == DEFAULT and not committed(r) and not ok(r)]
    if not missed:
        return "None."
    lead = ("Each one listed, never dropped; the last column is free control's verdict (free_control/instances.csv)."
            if classes is not None else
            "Each one listed, never dropped; free control has not been run on this folder "
            "(experiments/plots/nlink_free_control.py results/nlink writes free_control/, and this table then "
            "says whether free control reaches each).")
    rows = []
    for r in missed:
        name = f"{r['case']}#{r['instance']}"
        fc = classes.get(name, {}).get("class", "not run") if classes is not None else "not run"
        rows.append([name, r["status"], fmt(float(r["ft"])) if r.get("ft") else "-",
                     fmt(float(r["verified_ft"])) if r.get("verified_ft") else "-", int(float(r["cost"])), fc])
    return lead + "\n\n" + table(["instance", "status", "best fast ft", "verified ft", "cost", "free control"], rows)


def free_control_section(folder):
    path = folder / "free_control" / "instances.csv"
    if not path.is_file():
        return None, ("Free control has not been run on this folder's instances "
                      "(experiments/plots/nlink_free_control.py results/nlink writes free_control/).")
    classes = {r["instance"]: r for r in read_csv(path, ("instance", "class"))}
    summary = read_text(folder / "free_control" / "summary.md").strip()
    text = (f"The torques free (`pendubench optimal`, verified by CVODES) on {len(classes)} instances; "
            "free_control/README.md says which, how and by which command.\n\n"
            "Per pattern: the instances, how many the Fourier family solved, how many only free control\n"
            "reached, and the Fourier/free minimum-effort ratio at the Fourier solution's tf:\n\n" + summary)
    return classes, text


def leading_methods(runs, labels, reps):
    lead = [l for l in labels if (reps.get(l) or 1) >= 10]
    rows = []
    for l in lead:
        cells = [l]
        for g, _, _ in PATTERNS:
            rs = [r for r in runs if r["label"] == l and r["group"] == g and committed(r)]
            k, cost = sum(map(ok, rs)), sum(float(r["cost"]) for r in rs)
            cells.append(f"{rate(k, len(rs))} ({fmt(cost / k) if k else '-'})")
        rows.append(cells)
    return table(["optimizer"] + [n for _, _, n in PATTERNS], rows)


def every_optimizer(summary, labels):
    by = {(r["group"], r["label"]): r for r in summary}

    def cell(r):
        if r is None:
            return "-"
        return f"{int(r['successes'])}/{int(r['runs'])} ({fmt(float(r['ert_cost']))})"

    return table(["optimizer"] + [n for _, _, n in PATTERNS],
                 [[l] + [cell(by.get((g, l))) for g, _, _ in PATTERNS] for l in labels])


def fitness_timings(folder):
    """The two- and three-link fitness CPU times of fitness_benchmark.json (medians)."""
    path = folder / "fitness_benchmark.json"
    rows = {b["name"]: b for b in read_json(path)["benchmarks"] if b.get("aggregate_name") == "median"}
    two, three = rows.get("BM_FitnessCaseA_median"), rows.get("BM_FitnessThreeLink_median")
    if not two or not three:
        raise MissingInput("results/nlink/fitness_benchmark.json lacks the medians of BM_FitnessCaseA and "
                           "BM_FitnessThreeLink")
    us = {"ns": 1e-3, "us": 1.0, "ms": 1e3}
    return tuple(b["cpu_time"] * us[b["time_unit"]] for b in (two, three))


def case_steps(manifest):
    """Each committed case's fast-integrator steps: the case file's [integrator] steps where it sets
    them, else the automatic choice the manifest records for the instance (core/fidelity.h)."""
    given = {case["name"]: case.get("integrator", {}).get("steps") for case in run_case_files(manifest).values()}
    chosen = {i["name"]: i.get("steps") for i in manifest.get("resolved_instances", []) if i.get("instance") == 0}
    def text(g):
        if given.get(g):
            return f"{g} {given[g]} (the case file's)"
        return f"{g} {chosen[g]} (automatic)" if chosen.get(g) else f"{g} the default"
    return ", ".join(text(g) for g, _, _ in PATTERNS if g in given)


def figures(folder):
    runs = read_csv(folder / "runs.csv", ("group", "case", "instance", "label", "success", "status", "cost",
                                          "wall_s", "dimension", "ft", "verified_ft"))
    summary = read_csv(folder / "summary.csv", ("group", "label", "runs", "successes", "ert_cost"))
    manifest = read_json(folder / "manifest.json")
    labels = list(dict.fromkeys(r["label"] for r in summary))
    reps = {v["label"]: v.get("repetitions") for v in manifest.get("variants", [])}
    by_pattern, by_links = default_tables(runs)
    classes, free_control = free_control_section(folder)
    t2, t3 = fitness_timings(folder)
    return {
        "default": DEFAULT,
        "cap": CAP,
        "budget": budget_text(manifest, runs),
        "runs": manifest.get("runs", {}).get("completed", len(runs)),
        "jobs": manifest.get("jobs", "?"),
        "sweep_wall_s": fmt(manifest.get("sweep_wall_s")),
        "commit": str(manifest.get("git_commit", "?"))[:10],
        "default_by_pattern": by_pattern,
        "default_by_links": by_links,
        "missed_targets": missed_targets(runs, classes),
        "free_control": free_control,
        "leading_methods": leading_methods(runs, labels, reps),
        "every_optimizer": every_optimizer(summary, labels),
        "marginal_runs": sum(map(marginal, runs)),
        "fitness_three_link_us": f"{t3:.1f}",
        "fitness_ratio": f"{t3 / t2:.2f}",
        "fitness_case_a_us": f"{t2:.1f}",
        "case_steps": case_steps(manifest),
    }

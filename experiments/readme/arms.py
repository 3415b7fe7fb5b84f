"""Figures of results/arms/README.md: the default on random arms, before (a fixed 80 steps, fixed80/)
and after (the automatic fidelity, automatic/): success with Wilson intervals by link count and by
passive pattern, the fidelity the arms took, the polish's rescues, time to a verified solution by
size (cost in base rollouts, wall seconds, and wall in that arm's fitness evaluations from
fitness_times.csv), every miss with free control's verdict (automatic/free_control/instances.csv), and
the choice of portfolio's cycle on chains from its variants on chains of a tuning seed (cycle/,
cycle_screens/)."""
import shlex
import statistics
from collections import Counter

from common import MissingInput, fmt, rate, read_csv, read_json, table

SWEEPS = ("fixed80", "automatic")
NAMES = {"fixed80": "before: 80 steps", "automatic": "after: automatic"}


def p90(xs):
    xs = sorted(xs)
    return xs[max(0, int(0.9 * len(xs)) - 1)] if xs else None


def pattern(links, passive):
    return "first" if passive == 1 else "last" if passive == links else "interior"


def load(folder, sweep):
    runs = read_csv(folder / sweep / "runs.csv", ["instance", "success", "marginal", "cost", "wall_s", "steps",
                                                  "refinements", "polish_steps", "verified_ft", "status", "ft", "label", "polish_cost"])
    manifest = read_json(folder / sweep / "manifest.json")
    arms = {i["instance"]: i for i in manifest["resolved_instances"]}
    for r in runs:
        a = arms.get(int(r["instance"]))
        if a is None:
            raise MissingInput(f"results/arms/{sweep}/manifest.json lacks instance {r['instance']}")
        r["links"], r["passive"] = a["links"], a["passive"][0]
        r["pattern"] = pattern(a["links"], a["passive"][0])
        r["chosen_steps"] = a["steps"]
    return runs, manifest


def by(runs, key):
    out = {}
    for r in runs:
        out.setdefault(r[key], []).append(r)
    return dict(sorted(out.items()))


def success_table(sweeps, key, label):
    groups = sorted({r[key] for runs in sweeps.values() for r in runs}, key=lambda g: (str(type(g)), g))
    rows = []
    for g in groups + ["all"]:
        row = [g]
        for s in SWEEPS:
            runs = [r for r in sweeps[s] if g == "all" or r[key] == g]
            row.append(rate(sum(r["success"] == "1" for r in runs), len(runs)))
        rows.append(row)
    return table([label] + [NAMES[s] for s in SWEEPS], rows)


def time_table(sweeps, fitness_s):
    rows = []
    for s in SWEEPS:
        for links, runs in by(sweeps[s], "links").items():
            ok = [r for r in runs if r["success"] == "1"]
            if not ok:
                rows.append([NAMES[s], links, 0, "-", "-", "-", "-", "-", "-"])
                continue
            cost = [float(r["cost"]) for r in ok]
            wall = [float(r["wall_s"]) for r in ok]
            evals = [float(r["wall_s"]) / fitness_s[int(r["instance"])] for r in ok]
            rows.append([NAMES[s], links, len(ok), fmt(statistics.median(cost)), fmt(p90(cost)),
                         fmt(statistics.median(evals)), fmt(p90(evals)), fmt(statistics.median(wall)), fmt(p90(wall))])
    return table(["", "links", "solved", "median cost", "90th pct cost", "median wall (fitness evals)",
                  "90th pct", "median wall (s)", "90th pct"], rows)


def fidelity_table(runs):
    rows = []
    for links, rs in by(runs, "links").items():
        chosen = Counter(int(r["chosen_steps"]) for r in rs)
        ended = Counter(int(r["steps"]) for r in rs if r["steps"])
        rows.append([links, len(rs), ", ".join(f"{k}: {v}" for k, v in sorted(chosen.items())),
                     ", ".join(f"{k}: {v}" for k, v in sorted(ended.items())),
                     sum(int(r["refinements"] or 0) > 0 for r in rs)])
    return table(["links", "arms", "chosen steps: arms", "steps at the run's end: arms", "runs refined"], rows)


def polish_figures(runs):
    polished = [r for r in runs if int(r["polish_steps"] or 0) > 0]
    rescued = [r for r in polished if r["success"] == "1"]
    cost = [float(r["polish_cost"]) for r in rescued]
    share = [float(r["polish_cost"]) / float(r["cost"]) for r in rescued if float(r["cost"]) > 0]
    return len(polished), len(rescued), (fmt(statistics.median(cost)) if cost else "-"), \
        (f"{100 * statistics.median(share):.0f}%" if share else "-")


def misses(runs, free):
    rows = []
    for r in sorted(runs, key=lambda r: int(r["instance"])):
        if r["success"] == "1":
            continue
        f = free.get(f"arms#{r['instance']}")
        verdict = f["class"] if f else "not solved by free control's script (no row)"
        rows.append([f"arms#{r['instance']}", r["links"], r["passive"], r["status"] + (" (marginal)" if r["marginal"] == "1" else ""),
                     fmt(float(r["verified_ft"]) if r["verified_ft"] else None), r["steps"], verdict])
    return table(["instance", "links", "passive joint", "status", "verified ft", "steps", "free control"], rows) \
        if rows else "None."


CYCLES = ("cycle", "cycle_screens")


def cycle_table(folder):
    """portfolio's variants on the tuning chains: success by link count, and the cost of the solved runs."""
    rows, links_all = [], set()
    variants = {}
    for sweep in CYCLES:
        runs, _ = load(folder, sweep)
        for r in runs:
            variants.setdefault(r["label"], []).append(r)
            links_all.add(r["links"])
    links_all = sorted(links_all)
    for label, runs in variants.items():
        ok = [r for r in runs if r["success"] == "1"]
        cost = [float(r["cost"]) for r in ok]
        row = [label]
        for links in links_all:
            rs = [r for r in runs if r["links"] == links]
            row.append(f"{sum(r['success'] == '1' for r in rs)}/{len(rs)}")
        row += [rate(len(ok), len(runs)), fmt(statistics.median(cost)) if cost else "-", fmt(p90(cost)) if cost else "-"]
        rows.append(row)
    return table(["variant"] + [f"{n} links" for n in links_all] + ["all", "median cost (solved)", "90th pct"], rows)


def command_of(manifest):
    words = shlex.split(manifest["command"])
    words[0] = "build/pendubench"
    return " ".join(shlex.quote(w) for w in words)


def figures(folder):
    sweeps, manifests = {}, {}
    for s in SWEEPS:
        sweeps[s], manifests[s] = load(folder, s)
    times = read_csv(folder / "fitness_times.csv", ["instance", "fitness_s"])
    fitness_s = {int(t["instance"]): float(t["fitness_s"]) for t in times}
    free_rows = read_csv(folder / "automatic" / "free_control" / "instances.csv", ["instance", "class"])
    free = {r["instance"]: r for r in free_rows}
    after = sweeps["automatic"]
    polished, rescued, polish_cost, polish_share = polish_figures(after)
    before_ok = sum(r["success"] == "1" for r in sweeps["fixed80"])
    after_ok = sum(r["success"] == "1" for r in after)
    return {
        "arms": len(after),
        "build": manifests["automatic"]["git_commit"][:7] + (" (with uncommitted changes)" if manifests["automatic"]["git_dirty"] else ""),
        "sweep_minutes": " and ".join(f"{manifests[s]['sweep_wall_s'] / 60:.0f}" for s in SWEEPS),
        "regenerate_automatic": command_of(manifests["automatic"]),
        "regenerate_fixed80": command_of(manifests["fixed80"]),
        "before": rate(before_ok, len(sweeps["fixed80"])),
        "after": rate(after_ok, len(after)),
        "success_by_links": success_table(sweeps, "links", "links"),
        "success_by_pattern": success_table(sweeps, "pattern", "passive joint"),
        "fidelity_table": fidelity_table(after),
        "polished": polished,
        "rescued": rescued,
        "polish_cost": polish_cost,
        "polish_share": polish_share,
        "time_table": time_table(sweeps, fitness_s),
        "misses": misses(after, free),
        "misses_before": sum(r["success"] != "1" for r in sweeps["fixed80"]),
        "cycle_table": cycle_table(folder),
        "regenerate_cycle": command_of(read_json(folder / "cycle" / "manifest.json")),
        "regenerate_cycle_screens": command_of(read_json(folder / "cycle_screens" / "manifest.json")),
    }

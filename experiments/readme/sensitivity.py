"""Figures of results/sensitivity/README.md: what each suite of experiments/suites/sensitivity/ changes
against the base suite (read from the suite and case files the manifests name), Kendall's tau of each
ranking against the base one with its noise floor (tau.csv), which conclusions of
results/comparison/README.md hold (ranking_NAME.csv, successes_NAME.csv, bound_endings.csv and the
base's runs.csv) and what each change does to each method's successes.

The data files are written by experiments/plots/sensitivity.py. results/comparison's figures module
quotes some of these figures through the helpers here (Study, short_change, rank_of, count, ...)."""
import math
from pathlib import Path

from common import MissingInput, fmt, read_csv, read_json, read_toml, rel, table

# The methods the conclusions of results/comparison/README.md name.
DEFAULT = "portfolio"
GROUP = ("ipopt.shooting", "ipopt.multiple_shooting", "nlopt.ld_slsqp", "nlopt.ld_slsqp.eq", "nlopt.auglag.eq",
         "nlopt.ld_lbfgs")  # the constrained and exact-gradient local methods
MULTIPLE_SHOOTING = "ipopt.multiple_shooting"
PAPER_PSO = "pso"
COMBINED = (DEFAULT, "hybrid", "restarts")  # combinations of methods, not single methods
# The words of the verdicts, as numbers.
RARELY = 0.1  # "rarely": at most this share of the runs
MOVE = 2  # a rank "moves" when it changes by at least this many places
BARELY = 0.2  # "barely moves": a relative change below this share of the others' relative change
GAINS, LOSSES = 5, 3  # how many of the largest gains and losses each change's line names
NOT_SETTINGS = ("name", "title", "notes", "paper")  # keys of a case file that describe it, not set it


def root_of(folder):
    return Path(folder).resolve().parents[1]


def count(n):
    """An integer with a space between thousands, as the READMEs write budgets: 20 000."""
    return f"{int(n):,}".replace(",", " ")


def number(x):
    """A setting as a README writes it: 1, 0.001, 1e-8, 2 pi, "periodic"."""
    if isinstance(x, str):
        return f'"{x}"'
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return str(x)
    if math.isclose(x, 2 * math.pi):
        return "2 pi"
    if float(x).is_integer() and abs(x) < 1e6:
        return str(int(x))
    text = f"{x:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def value(v):
    if isinstance(v, list):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
    return number(v)


def flat(d, prefix=""):
    """A case file's tables as dotted keys (controller.w); controller.fixed stays one value."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict) and k != "fixed":
            out.update(flat(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def setting(root, run_folder):
    """What a run folder ran: its manifest, suite file, budget, eps0, case settings per group (from
    manifest.json and the suite and case files it names) and its seed-independent labels."""
    manifest = read_json(Path(run_folder) / "manifest.json")
    suite_path = root / manifest["suite"]["path"]
    suite = read_toml(suite_path)
    cases = {}
    for c in suite.get("cases", []):
        path = (suite_path.parent / c["file"]).resolve()
        case = flat(read_toml(path))
        cases[c.get("group", case.get("name"))] = (path, {k: v for k, v in case.items()
                                                           if k.split(".")[0] not in NOT_SETTINGS})
    case_eps0 = [v.get("fitness.eps0") for _, v in cases.values()]
    return {
        "dir": Path(run_folder),
        "manifest": manifest,
        "suite_path": suite_path,
        "suite": suite,
        "budget": manifest["budget"]["max_cost"],
        "eps0": suite.get("eps0", case_eps0[0] if case_eps0 else None),
        "eps0_override": "eps0" in suite,
        "cases": cases,
        "seed_independent": [v["label"] for v in manifest.get("variants", []) if v.get("seed_independent")],
    }


def differences(base, var):
    """[(key, new, old)]: what a variant folder ran differently from the base: the budget, eps0, and
    each case setting that differs (named once when every case differs alike)."""
    out = []
    if var["budget"] != base["budget"]:
        out.append(("budget", var["budget"], base["budget"]))
    if var["eps0"] != base["eps0"]:
        out.append(("eps0", var["eps0"], base["eps0"]))
    seen = {}
    for group, (_, settings) in var["cases"].items():
        old = base["cases"].get(group, (None, {}))[1]
        for k in list(settings) + [k for k in old if k not in settings]:
            if k == "fitness.eps0" and var["eps0_override"]:
                continue
            if settings.get(k) != old.get(k):
                seen.setdefault((k, repr(settings.get(k)), repr(old.get(k))), (k, settings.get(k), old.get(k)))
    out += list(seen.values())
    names = [[o["name"] for o in s["suite"].get("optimizers", [])] for s in (var, base)]
    if names[0] != names[1]:
        out.append(("optimizers", "another list", "the base's"))
    polish = [sorted(o["name"] for o in s["suite"].get("optimizers", []) if o.get("polish")) for s in (var, base)]
    if polish[0] != polish[1]:
        out.append(("polish", "on for every method" if polish[0] == sorted(names[0]) else ", ".join(polish[0]),
                    "portfolio's default only"))
    return out


def what_differs(base, var, diffs):
    """The table cell: each difference with the base's value, and the case files it comes from."""
    parts = []
    for key, new, old in diffs:
        if key == "budget":
            parts.append(f"{count(new)} rollouts per run instead of {count(old)}")
        elif key == "eps0":
            parts.append(f"eps0 = {number(new)} instead of {number(old)}"
                         + (" (suite override)" if var["eps0_override"] else ""))
        elif key == "polish":
            parts.append(f"the reference polish (core/polish.h) {new} instead of {old}")
        elif old is None:
            parts.append(f"`{key} = {value(new)}` (not set in the base)")
        elif new is None:
            parts.append(f"`{key}` unset (the base has {value(old)})")
        else:
            parts.append(f"`{key} = {value(new)}` instead of {value(old)}")
    files = sorted({rel(p) for p, _ in var["cases"].values()} - {rel(p) for p, _ in base["cases"].values()})
    return "; ".join(parts or ["nothing"]) + (" (" + ", ".join(f"`{f}`" for f in files) + ")" if files else "")


def short_change(diffs):
    """A few words for a change: w = [1, 10]; budget 5 000; beta1 = 1 and beta2 = 1."""
    parts = []
    for key, new, _ in diffs:
        if key == "budget":
            parts.append(f"budget {count(new)}")
        elif key == "eps0":
            parts.append(f"eps0 {number(new)}")
        elif key == "polish":
            parts.append(f"polish {new}")
        else:
            parts.append(f"{key.split('.')[-1]} = {value(new).strip(chr(34))}")
    return " and ".join(parts)


def tau_rows(folder):
    """(the base row, the changes' rows) of tau.csv, in its order (that of sensitivity.py's command)."""
    rows = read_csv(Path(folder) / "tau.csv", ("change", "folder", "kendall_tau_b", "lo95", "hi95", "draws"))
    base = next((r for r in rows if r["change"].startswith("base")), None)
    if base is None:
        raise MissingInput(f"{rel(Path(folder) / 'tau.csv')} lacks the base row (base, resampled)")
    return base, [r for r in rows if r is not base]


def ranking(folder, name):
    return read_csv(Path(folder) / f"ranking_{name}.csv",
                    ("rank", "label", "successes", "runs", "ert_cost", "base_rank"))


def rank_of(rows, label, key="rank"):
    return int(next(r[key] for r in rows if r["label"] == label))


def base_counts(base_folder):
    """label -> [successes, runs] of the base folder's runs.csv, pooled over its groups."""
    out = {}
    for r in read_csv(Path(base_folder) / "runs.csv", ("label", "success")):
        c = out.setdefault(r["label"], [0, 0])
        c[0] += r["success"] == "1"
        c[1] += 1
    return out


def successes(folder, name):
    """label -> (base successes, successes, runs), pooled over the case groups of successes_NAME.csv."""
    out = {}
    for r in read_csv(Path(folder) / f"successes_{name}.csv", ("label", "base_successes", "successes", "runs")):
        b, s, n = out.get(r["label"], (0, 0, 0))
        out[r["label"]] = (b + int(r["base_successes"] or 0), s + int(r["successes"]), n + int(r["runs"]))
    return out


def compress(ranks):
    """Ranks as sorted ranges: 2-6, 8."""
    ranks, out, i = sorted(ranks), [], 0
    while i < len(ranks):
        j = i
        while j + 1 < len(ranks) and ranks[j + 1] == ranks[j] + 1:
            j += 1
        out.append(str(ranks[i]) if i == j else f"{ranks[i]}-{ranks[j]}")
        i = j + 1
    return ", ".join(out)


def listing(items):
    """a, b and c."""
    items = list(items)
    if len(items) < 2:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def marginal_runs(run_folder):
    return sum(r["marginal"] == "1" for r in read_csv(Path(run_folder) / "runs.csv", ("marginal",)))


def single_start_gradient(var):
    """The labels that start once from the seeded point (start = "random" in the suite) and take
    derivatives (derivative_rollouts > 0 in the folder's runs.csv)."""
    local = {o["name"] for o in var["suite"].get("optimizers", []) if o.get("start") == "random"}
    gradient = {r["label"] for r in read_csv(var["dir"] / "runs.csv", ("label", "derivative_rollouts"))
                if float(r["derivative_rollouts"] or 0) > 0}
    return local & gradient


class Study:
    """The folder's files as the tables need them, read once: the base and each change's setting, its
    differences from the base, ranking and successes."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.root = root_of(folder)
        self.base_row, self.rows = tau_rows(folder)
        self.names = [r["change"] for r in self.rows]
        self.base = setting(self.root, self.root / self.base_row["folder"])
        self.var = {r["change"]: setting(self.root, self.root / r["folder"]) for r in self.rows}
        self.diffs = {n: differences(self.base, self.var[n]) for n in self.names}
        self.rank = {n: ranking(folder, n) for n in self.names}
        self.succ = {n: successes(folder, n) for n in self.names}
        self.base_n = base_counts(self.base["dir"])
        self.base_rank = {r["label"]: int(r["base_rank"]) for r in self.rank[self.names[0]] if r["base_rank"]}
        self.seed_independent = self.base["seed_independent"]

    def runs_of(self, name, label):
        return rank_of(self.rank[name], label, "runs")

    def s_of(self, name, label):
        return rank_of(self.rank[name], label, "successes")

    def largest_budget(self):
        """The change with the largest budget above the base's, or None."""
        more = [n for n in self.names if self.var[n]["budget"] > self.base["budget"]]
        return max(more, key=lambda n: self.var[n]["budget"]) if more else None


def changes_table(st):
    return table(["change", "suite", "what differs"],
                 [[n, f"`{st.var[n]['suite_path'].name}`", what_differs(st.base, st.var[n], st.diffs[n])]
                  for n in st.names])


def interval(r, digits=3):
    return f"[{float(r['lo95']):.{digits}f}, {float(r['hi95']):.{digits}f}]"


def tau_table(st):
    b = st.base_row
    top = sorted(st.base_rank, key=st.base_rank.get)[:5]
    rows = [[f"{b['change']} ({b['folder']})", f"{float(b['kendall_tau_b']):g} {interval(b)}", ", ".join(top)]]
    rows += [[r["change"], f"{float(r['kendall_tau_b']):.3f} {interval(r)}",
              ", ".join(x["label"] for x in st.rank[r["change"]][:5])] for r in st.rows]
    return table(["change", "Kendall tau-b against the base ranking [95% bootstrap CI]", "top 5"], rows)


def tau_reading(st):
    """Which changes reorder the ranking beyond the noise floor, and how far single methods move."""
    lo = float(st.base_row["lo95"])
    below = [r for r in st.rows if float(r["hi95"]) < lo]
    point = [r["change"] for r in st.rows if r not in below and float(r["kendall_tau_b"]) < lo]
    moves = {n: max(abs(int(x["rank"]) - int(x["base_rank"])) for x in st.rank[n] if x["base_rank"])
             for n in st.names}
    floor = interval(st.base_row)
    if below:
        one = len(below) == 1
        which = ("only " if one else "") + listing(f"{r['change']} (interval {interval(r)})" for r in below)
        text = (f"Of the {len(st.rows)} changes, {which} reorder{'s' if one else ''} the ranking as a whole beyond "
                f"what resampling the base's own runs does: {'its interval lies' if one else 'their intervals lie'} "
                f"wholly below the floor's {floor}; every other change's interval overlaps the floor's")
    else:
        text = (f"Of the {len(st.rows)} changes, none reorders the ranking as a whole beyond what resampling the "
                f"base's own runs does: every interval overlaps the floor's {floor}")
    if point:
        text += (f", the point estimate{'s' if len(point) > 1 else ''} of {listing(point)} "
                 f"lie{'' if len(point) > 1 else 's'} below it")
    return (text + f", and every change moves some method by {min(moves.values())} places or more (the largest "
            "move per change: " + ", ".join(f"{k} {v}" for k, v in moves.items()) + ").")


def default_row(st):
    """The default solves every run and ranks first."""
    s0, n0 = st.base_n[DEFAULT]
    cells, missed, not_first = [f"{s0}/{n0}, rank {st.base_rank[DEFAULT]}"], [], []
    for n in st.names:
        s, runs, r = st.s_of(n, DEFAULT), st.runs_of(n, DEFAULT), rank_of(st.rank[n], DEFAULT)
        cells.append(f"{s}/{runs}, {r}")
        if s < runs:
            missed.append(f"at {n} it misses {runs - s}")
        if r != 1:
            not_first.append(f"at {n} it ranks {r}")
    if s0 < n0:
        missed.insert(0, f"in the base it misses {n0 - s0}")
    if st.base_rank[DEFAULT] != 1:
        not_first.insert(0, f"in the base it ranks {st.base_rank[DEFAULT]}")
    if not missed and not not_first:
        verdict = "yes, and it ranks first everywhere"
    elif not not_first:
        verdict = "it ranks first everywhere, but " + "; ".join(missed)
    else:
        verdict = "no: " + "; ".join(missed + not_first)
    return [f"{DEFAULT} solves every run"] + cells + [verdict]


def group_row(st):
    """The constrained and exact-gradient local methods are the most reliable single methods."""
    base_ranks = {l: st.base_rank[l] for l in GROUP}
    base_order = sorted(GROUP, key=base_ranks.get)
    cells, clean, intruded, order_moves = [compress(base_ranks.values())], [], [], 0

    def among(rank_of_label, top):
        return [l for l, r in rank_of_label.items() if l not in GROUP and l != DEFAULT and r < top]

    for n in st.names:
        ranks = {x["label"]: int(x["rank"]) for x in st.rank[n]}
        g = {l: ranks[l] for l in GROUP}
        cells.append(compress(g.values()))
        others = among(ranks, max(g.values()))
        if others:
            by = {x["label"]: x for x in st.rank[n]}
            intruded.append(f"{n}: " + ", ".join(f"{l} {by[l]['successes']}/{by[l]['runs']}"
                                                 for l in sorted(others, key=ranks.get)))
        else:
            clean.append(n)
        order_moves += sorted(GROUP, key=g.get) != base_order
    verdict = ("as a group " + ("yes in the base" if not among(st.base_rank, max(base_ranks.values()))
                                else "not even in the base")
               + (f" and under {listing(clean)}" if clean else "")
               + ("; other methods rank among them under " + "; ".join(intruded) if intruded else "")
               + (f"; their order moves under {order_moves} of the {len(st.names)} changes" if order_moves
                  else "; their order holds"))
    return (["the constrained and exact-gradient local methods (Ipopt, SLSQP, SLSQP.eq, AUGLAG.eq, L-BFGS) are "
             "the most reliable single methods: their ranks"] + cells + [verdict])


def multiple_shooting_row(st):
    """Multiple shooting is the best single method."""
    ms_s, ms_n = st.base_n[MULTIPLE_SHOOTING]
    ms_rank = st.base_rank[MULTIPLE_SHOOTING]
    cells, moved = [f"{ms_s}/{ms_n}, rank {ms_rank}"], []
    for n in st.names:
        s, r = st.s_of(n, MULTIPLE_SHOOTING), rank_of(st.rank[n], MULTIPLE_SHOOTING)
        cells.append(f"{s}, {r}")
        if abs(r - ms_rank) >= MOVE:
            moved.append(f"{n} (rank {r}, {s - ms_s:+d} successes)")
    best = min((l for l in st.base_rank if l not in COMBINED), key=st.base_rank.get)
    verdict = ("yes in the base" if best == MULTIPLE_SHOOTING else
               f"no: {best} ({st.base_n[best][0]}/{st.base_n[best][1]}) ranks above it in the base")
    if moved:
        verdict += f"; its rank moves by {MOVE} or more places under {listing(moved)}"
    return [f"{MULTIPLE_SHOOTING} is the best single method"] + cells + [verdict]


def pso_row(st):
    """The paper's PSO rarely reaches eps0 at this budget."""
    p_s, p_n = st.base_n[PAPER_PSO]
    cells, more = [f"{p_s}/{p_n}"], []
    for n in st.names:
        s, runs = st.s_of(n, PAPER_PSO), st.runs_of(n, PAPER_PSO)
        cells.append(f"{s}/{runs}")
        if s > RARELY * runs:
            ratio = st.var[n]["budget"] / st.base["budget"]
            more.append(f"{n} ({s}/{runs}" + (f", {ratio:g} times the budget)" if ratio != 1 else ")"))
    verdict = (f"yes at {count(st.base['budget'])} rollouts" if p_s <= RARELY * p_n else "no")
    verdict += f" (at most {RARELY:.0%} of the runs)" + (f"; not under {listing(more)}" if more
                                                          else ", under every change")
    return ["the paper's PSO rarely reaches eps0 at this budget"] + cells + [verdict]


def bound_row(st):
    """Unsuccessful local runs end on a box bound, mostly a phase (bound_endings.csv)."""
    columns = ("change", "failed_runs", "on_bound", "phase_on_bound", "amplitude_on_bound")
    ends = {r["change"]: r for r in read_csv(st.folder / "bound_endings.csv", columns)}
    if any(n not in ends for n in ["base"] + st.names):
        raise MissingInput(f"{rel(st.folder / 'bound_endings.csv')} lacks a row of the base or of a change")
    cells, share, phase, amplitude, tie = [], [], [], [], []
    for n in ["base"] + st.names:
        f, b, p, a = (int(ends[n][k]) for k in columns[1:])
        cells.append(f"{b} ({p} / {a}) of {f}")
        share.append(b / f if f else math.nan)
        (phase if p > a else amplitude if a > p else tie).append("the base" if n == "base" else n)
    bound = value(next(iter(st.base["cases"].values()))[1].get("controller.amplitude"))
    verdict = (("on a bound yes" if min(share) > 0.5 else "on a bound not always")
               + f" ({100 * min(share):.0f}% to {100 * max(share):.0f}% of them); mostly a phase only in "
               f"{listing(phase) or 'none'}; the amplitude bound {bound} more often under "
               f"{listing(amplitude) or 'none'}" + (f", as often under {listing(tie)}" if tie else ""))
    return (["unsuccessful local runs end on a box bound, mostly a phase (failed ceres.lm, ceres.dogleg, "
             "nlopt.ld_lbfgs runs: on a bound (with a phase / an amplitude on its bound) of all, "
             "`bound_endings.csv`)"] + cells + [verdict])


def local_against_others(st):
    """(change, (single-start gradient methods' successes in the base, there; the others' in the base,
    there)) at the largest budget, or None when no change raises the budget."""
    n = st.largest_budget()
    if n is None:
        return None
    local, succ = single_start_gradient(st.var[n]), st.succ[n]
    return n, (sum(b for l, (b, _, _) in succ.items() if l in local),
               sum(s for l, (_, s, _) in succ.items() if l in local),
               sum(b for l, (b, _, _) in succ.items() if l not in local),
               sum(s for l, (_, s, _) in succ.items() if l not in local))


def budget_row(st):
    """A single-start gradient method's successes are bought by its starts, not its budget."""
    n, (lb, lv, ob, ov) = local_against_others(st)
    cells = ["-"] + ["-" if m != n else f"{lb} -> {lv}, the others {ob} -> {ov}" for m in st.names]
    rl, ro = (lv - lb) / lb, (ov - ob) / ob
    verdict = ("yes" if abs(rl) < BARELY * abs(ro) else "no") + f": {100 * rl:+.0f}% against {100 * ro:+.0f}%"
    return ([f"a single-start gradient method's successes are bought by its starts, not its budget: with "
             f"{st.var[n]['budget'] / st.base['budget']:g}x the budget their successes (start = \"random\", "
             "derivatives used) barely move, the others' do"] + cells + [verdict])


def conclusions(st):
    """Which conclusions of results/comparison/README.md hold under each change."""
    rows = [default_row(st), group_row(st), multiple_shooting_row(st), pso_row(st), bound_row(st)]
    if st.largest_budget():
        rows.append(budget_row(st))
    return table(["conclusion (results/comparison/README.md)", "base"] + st.names + ["holds?"], rows)


def does(st, n):
    """One change's line: what it sets, the totals, the largest gains and losses, the leader, the
    marginal runs."""
    succ = st.succ[n]
    tb, tv = sum(b for b, _, _ in succ.values()), sum(s for _, s, _ in succ.values())

    def item(l):
        b, s, runs = succ[l]
        return f"{l} {b} -> {s}" + (f" (of {runs} distinct runs)" if l in st.seed_independent else "")

    delta = sorted(succ, key=lambda l: (succ[l][0] - succ[l][1], l))
    gains = [l for l in delta if succ[l][1] > succ[l][0]][:GAINS]
    losses = sorted((l for l in succ if succ[l][1] < succ[l][0]), key=lambda l: (succ[l][1] - succ[l][0], l))[:LOSSES]
    first, base_first = st.rank[n][0]["label"], min(st.base_rank, key=st.base_rank.get)
    m = marginal_runs(st.var[n]["dir"])
    return (f"{short_change(st.diffs[n])}: {tb} -> {tv} successes over all methods; most gained: "
            f"{', '.join(map(item, gains)) or 'none'}; most lost: {', '.join(map(item, losses)) or 'none'}; "
            f"first: {first}" + (" as in the base" if first == base_first else f" (base: {base_first})")
            + f"; {m} marginal run{'' if m == 1 else 's'}")


def does_key(name):
    return "does_" + "".join(c if c.isalnum() else "_" for c in name)


def figures(folder):
    st = Study(folder)
    names, manifests = st.names, [st.base["manifest"]] + [st.var[n]["manifest"] for n in st.names]
    suites = sorted(p.stem for p in (st.root / "experiments" / "suites" / "sensitivity").glob("*.toml"))
    not_run = [s for s in suites if s not in names]
    jobs = sorted({str(m.get("jobs", "?")) for m in manifests})
    commits = sorted({str(m.get("git_commit", "?"))[:10] for m in manifests})
    si = st.seed_independent
    largest = st.largest_budget()
    out = {
        "status": (f"all {len(names)} changes are run and compared below" if not not_run else
                   f"{len(names)} of {len(suites)} changes are run and compared below; not yet: "
                   + ", ".join(not_run)),
        "base_suite": rel(st.base["suite_path"]),
        "base_repetitions": st.base["manifest"]["repetitions"],
        "base_budget": count(st.base["budget"]),
        "changes_table": changes_table(st),
        "change_names": " ".join(names),
        "jobs": st.base["manifest"].get("jobs", 2),
        "base_folder": st.base_row["folder"],
        "sweeps": ", ".join(f"{n} {m['sweep_wall_s']:.0f} s" for n, m in zip(["base"] + names, manifests)),
        "build": (f"the same build (git {commits[0]}" if len(commits) == 1 else
                  f"the builds git {', '.join(commits)} (") + "; manifest.json of each folder)",
        "job_text": f"{jobs[0]} jobs each" if len(jobs) == 1 else "jobs " + ", ".join(jobs),
        "seed_independent": listing(si) or "no method",
        "seed_independent_runs": "/".join(map(str, sorted({st.base_n[l][1] for l in si}))) or "-",
        "tau_table": tau_table(st),
        "tau_reading": tau_reading(st),
        "runs_per_method": max(n for _, n in st.base_n.values()),
        "conclusions": conclusions(st),
        "budget_largest": count(st.var[largest]["budget"]) if largest else "-",
    }
    out.update({does_key(n): does(st, n) for n in names})
    if "w1" in st.var:
        lo = min(v["controller.w"][0] for _, v in st.var["w1"]["cases"].values())
        out["w1_tf_s"] = fmt(2 * math.pi / lo)
    return out

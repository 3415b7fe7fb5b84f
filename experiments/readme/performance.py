"""Figures of results/performance/README.md: the run's commit, duration and load (load.txt); the
default scheme's accuracy and cost against the other tableaux and step counts (bench.json); the SIMD
batches against issue 11's targets (comparison.json); the memory of a long suite (suite_scale.md);
the time to a verified solution before and after the Ipopt cuts (time_to_solution*/summary.json and
runs_*.csv); where the Ipopt methods' time goes (ipopt_profile.md, ipopt_profile_before.md)."""
import re

from common import MissingInput, fmt, read_csv, read_json, read_text, rel, table
from portfolio import TARGET_EVALUATIONS

UNIT_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}

# Issue 11's targets for the SIMD batches (per point over the scalar fitness, the PSO generation's
# speedup, the fastest scipy over the AVX-512 batch); the memory and time-to-solution targets are
# stated in suite_scale.md and time_to_solution/summary.md themselves.
TARGET_AVX512 = 5
TARGET_AVX2 = 3
TARGET_PSO = 4
TARGET_SCIPY = 1000
OLD_DEFAULT = ("Rk4", 700)  # the scheme and step count the default replaced
PARAMS = ("w", "A1", "A2", "A3", "A4", "phi1", "phi2", "phi3", "phi4", "tf_s")


def sci(x):
    """2.1e-11, 8.8e-9: one decimal, the exponent without padding (as comparison.md is read)."""
    return short(f"{x:.1e}")


def short(x):
    """A number as %g, the exponent without padding: 1e-7."""
    t = x if isinstance(x, str) else f"{x:g}"
    if "e" not in t:
        return t
    m, e = t.split("e")
    return f"{m}e{int(e)}"


def thousands(n):
    return f"{int(n):,}".replace(",", " ")


def pct(x, digits=0):
    return f"{100 * x:.{digits}f}%"


# --- bench.json -------------------------------------------------------------------------------

def medians(path):
    """Google Benchmark medians (and non-aggregate rows) by run name, with times in us."""
    data = read_json(path)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        b = dict(b, cpu_us=b["cpu_time"] * UNIT_US[b["time_unit"]], real_us=b["real_time"] * UNIT_US[b["time_unit"]])
        rows[b.get("run_name", b["name"])] = b
    return data, rows


def need(rows, name, path):
    if name not in rows:
        raise MissingInput(f"{rel(path)} lacks the benchmark {name}")
    return rows[name]


def repetitions(data, path):
    reps = {b.get("repetitions") for b in data["benchmarks"] if b.get("aggregate_name") == "median"}
    if len(reps) != 1:
        raise MissingInput(f"{rel(path)}: no single repetition count of its medians ({sorted(map(str, reps))})")
    return reps.pop()


def steps_rows(b):
    """(scheme, steps) -> row of BM_FitnessVsSteps<Scheme>/steps."""
    out = {}
    for name, r in b.items():
        m = re.match(r"BM_FitnessVsSteps<(\w+)Scheme>/(\d+)$", name)
        if m:
            out[(m.group(1), int(m.group(2)))] = r
    return out


def scheme_section(b, path):
    steps = steps_rows(b)
    fit = need(b, "BM_FitnessCaseA", path)
    default = int(fit["steps"])
    d80, old = steps.get(("Dop853", default)), steps.get(OLD_DEFAULT)
    d40 = steps.get(("Dop853", default // 2))
    if not (d80 and old and d40):
        raise MissingInput(f"{rel(path)} lacks BM_FitnessVsSteps rows of DOP853 at {default} and {default // 2} "
                           f"steps or of RK4 at {OLD_DEFAULT[1]}")

    def stages(s):
        per = {r["stages"] / r["steps"] for (k, _), r in steps.items() if k == s}
        return f"{per.pop():.0f}" if len(per) == 1 else "?"

    # The reference's floor: the DOP853 rows from the step count with the smallest error on.
    dop = sorted((n, r) for (k, n), r in steps.items() if k == "Dop853")
    best = min(range(len(dop)), key=lambda i: dop[i][1]["terminal_err"])
    floor = dop[best:]
    floor_text = (", ".join(f"{sci(r['terminal_err'])} at {n}" for n, r in floor) + " steps")

    box = []
    for name, r in b.items():
        m = re.match(r"BM_BoxAccuracy<(\w+)Scheme>/(\d)/(\d+)$", name)
        if m:
            box.append((int(m.group(2)), m.group(1), int(m.group(3)), r))
    if not box:
        raise MissingInput(f"{rel(path)} lacks the BM_BoxAccuracy rows")
    box.sort(key=lambda t: (t[0], {"Dop853": 0, "Rk6": 1, "Rk4": 2}.get(t[1], 3), t[2]))
    points = {round(r["items_per_second"] * r["real_us"] * 1e-6) for *_, r in box}
    by = {(c, s, n): r for c, s, n, r in box}
    box_table = table(
        ["case", "scheme / steps", "median", "90th percentile", "worst", "CPU us per point"],
        [["B" if c else "A", f"{s.upper()} / {n}", sci(r['terminal_err']), sci(r['terminal_err_p90']),
          sci(r['terminal_err_max']), f"{r['cpu_us'] / (r['items_per_second'] * r['real_us'] * 1e-6):.1f}"]
         for c, s, n, r in box]).replace("|---|---|---|---|---|---|", "|---|---|---:|---:|---:|---:|")
    harmonics = [int(m.group(1)) for m in (re.match(r"BM_FitnessVsHarmonics/(\d+)$", n) for n in b) if m]
    if not harmonics:
        raise MissingInput(f"{rel(path)} lacks the BM_FitnessVsHarmonics rows")
    rk6 = []
    for c in (0, 1):
        a, o = by.get((c, "Rk6", 160)), by.get((c, "Rk4", 700))
        if a and o:
            rk6.append(f"Case {'B' if c else 'A'} " + ", ".join(
                f"{a[k] / o[k]:.2f}" for k in ("terminal_err", "terminal_err_p90", "terminal_err_max")))
    r6, d8 = by.get((0, "Rk6", 160)), by.get((0, "Dop853", default))
    if not (rk6 and r6 and d8):
        raise MissingInput(f"{rel(path)} lacks BM_BoxAccuracy rows of RK6/160, RK4/700 and DOP853/{default}")
    rk6_text = (f"RK6 at 160 steps over RK4/700 (the ratio of their terminal_err at the median, the 90th\n"
                f"  percentile and the worst point; below 1: RK6 more accurate):\n  {'; '.join(rk6)}, at "
                f"{pct(r6['cpu_us'] / d8['cpu_us'] - 1)} more CPU per point than DOP853/{default} on Case A")
    return {
        "default_steps": default,
        "rk6_stages": stages("Rk6"),
        "dop853_stages": stages("Dop853"),
        "rk4_stages": stages("Rk4"),
        "fitness_err": sci(fit['terminal_err']),
        "old_default_err": sci(old['terminal_err']),
        "old_default_us": f"{old['cpu_us']:.2f}",
        "default_steps_us": f"{d80['cpu_us']:.2f}",
        "default_over_old": f"{d80['cpu_us'] / old['cpu_us']:.2f}",
        "reference_floor": floor_text,
        "box_points": points.pop() if len(points) == 1 else "?",
        "box_table": box_table,
        "rk6_against_rk4": rk6_text,
        "half_steps": default // 2,
        "half_steps_err": sci(d40['terminal_err']),
        "half_steps_cost": f"{d40['cpu_us'] / d80['cpu_us']:.2f}",
        "harmonics": f"{min(harmonics)}..{max(harmonics)}",
    }


# --- comparison.json: the verification ---------------------------------------------------------

TARGET_VERIFY_US = 1000  # issue 25: a verification costs at most 1 ms on Case A


def verify_section(c, path):
    try:
        v, fit = c["verify"], c["fitness"]["cpu_us"]
        methods = {m: v["method"][m] for m in ("bdf", "adams", "rk78")}
    except KeyError as e:
        raise MissingInput(f"{rel(path)} lacks {e} of the verification")
    met = "met" if v["cpu_us"] <= TARGET_VERIFY_US else f"missed by {pct(v['cpu_us'] / TARGET_VERIFY_US - 1)}"
    rows = [["the pair (`BM_VerifyCaseA`)", f"{v['cpu_us']:.0f} us = {v['cpu_us'] / fit:.0f} fitness evaluations",
             short(f"{v['terminal_err']:.2g}"), f"<= {TARGET_VERIFY_US} us ({met})"]]
    for m, what in (("adams", "CVODES Adams-Moulton alone (reported figure)"),
                    ("rk78", "Runge-Kutta-Fehlberg 7(8) alone (check figure)"),
                    ("bdf", "CVODES BDF alone (the reported figure before the pair)")):
        rows.append([what, f"{methods[m]['cpu_us']:.0f} us", short(f"{methods[m]['terminal_err']:.2g}"), "-"])
    text = table(["figure", "CPU", "terminal_err", "issue 25's target"], rows).replace("|---|---|---|---|",
                                                                                       "|---|---:|---:|---:|")
    apart = short(f"{v['ft_rel_diff']:.2g}")
    return {"verify_table": text + f"\n\nThe pair's two ft figures lie {apart} apart (relative) "
                                   "on this point; terminal_err is against BDF at rtol 1e-13 (the same family as the last row, "
                                   "which flatters that row)."}


# --- comparison.json: the SIMD batches --------------------------------------------------------

def target_cell(value, target, fraction):
    """'1/5 (met)' or '1/5 (missed by 4%)' for a speedup `value` against `target`."""
    name = f"1/{target}" if fraction else f"{target}x"
    return f"{name} (met)" if value >= target else f"{name} (missed by {pct(1 - value / target)})"


def simd_section(c, path, b, bench_path):
    fit = c["fitness"]["cpu_us"]
    batch, chain, pg = c.get("batch", {}), c.get("chain_batch", {}), c["pso_generation"]
    try:
        a512, a2 = batch["avx512/40"], batch["avx2/40"]
        c512, c2 = chain["avx512/40"], chain["avx2/40"]
        pso_scalar, pso_batch = pg["scalar_threads1_cpu_us"], pg["batch_threads1_cpu_us"]
    except KeyError as e:
        raise MissingInput(f"{rel(path)} lacks {e} of the SIMD batches")
    s512, s2 = 1 / a512["ratio_to_scalar_fitness"], 1 / a2["ratio_to_scalar_fitness"]
    fastest = min(c["scipy"], key=lambda m: c["scipy"][m]["cpu_us"])
    over = a512["ratio_fastest_scipy_over_batch"]
    speed = pg["batch_speedup_threads1_cpu"]
    pso = need(b, "BM_PsoGenerationCaseA/1/real_time", bench_path)
    particles = round(pso["items_per_second"] * pso["real_us"] * 1e-6)  # items = particles evaluated
    n = a512["points"]
    rows = [
        [f"Case A, {n} points, AVX-512, per point / scalar fitness ({fit:.2f} us)",
         f"{a512['cpu_us_per_point']:.2f} us = 1/{s512:.2f}", target_cell(s512, TARGET_AVX512, True)],
        [f"Case A, {a2['points']} points, AVX2", f"{a2['cpu_us_per_point']:.2f} us = 1/{s2:.2f}",
         target_cell(s2, TARGET_AVX2, True)],
        [f"three links, {c512['points']} points, AVX-512 / AVX2, per point / scalar fitness "
         f"({c512['scalar_fitness_cpu_us']:.2f} us)",
         f"1/{1 / c512['ratio_to_scalar_fitness']:.2f} / 1/{1 / c2['ratio_to_scalar_fitness']:.2f}", "-"],
        [f"paper-PSO generation of {particles} particles, 1 thread, CPU",
         f"{pso_scalar:.0f} -> {pso_batch:.0f} us: {speed:.2f}x", target_cell(speed, TARGET_PSO, False)],
        [f"scipy `solve_ivp` {fastest} ({c['scipy'][fastest]['cpu_us']:.0f} us) over the AVX-512 batch, per point",
         f"{over:.0f}x", target_cell(over, TARGET_SCIPY, False)],
    ]
    text = table(["figure", "value", "issue 11's target"], rows)
    text = text.replace("|---|---|---|", "|---|---:|---:|")
    missed = [n for n, v, t in (("AVX-512", s512, TARGET_AVX512), ("AVX2", s2, TARGET_AVX2),
                                ("PSO", speed, TARGET_PSO), ("scipy", over, TARGET_SCIPY)) if v < t]
    lead = (f"So the {' and '.join(missed)} target{'s are' if len(missed) > 1 else ' is'} missed by what libm's "
            f"per-lane sincos costs;\nmeeting {'them' if len(missed) > 1 else 'it'} needs" if missed else
            "No target is missed; going faster still would need")
    diffs = [v["max_rel_diff_vs_scalar"] for v in list(batch.values()) + list(chain.values())]
    return {
        "simd_table": text,
        "particles": particles,
        "simd_missed": lead,
        "max_rel_diff": fmt(max(diffs)),
        "avx512_gain": pct(a2["cpu_us_per_point"] / a512["cpu_us_per_point"] - 1),
        "avx2_us": f"{a2['cpu_us_per_point']:.2f}",
        "avx512_us": f"{a512['cpu_us_per_point']:.2f}",
    }


# --- load.txt, suite_scale.md ------------------------------------------------------------------

def run_log(folder):
    path = folder / "load.txt"
    lines = read_text(path).splitlines()
    head = re.match(r"# bench/run_comparison.sh, BUILD=(\S+), commit (\w+), (\S+)", lines[0]) if lines else None
    parts = [re.match(r"(.+?): load average ([\d.]+) [\d.]+ [\d.]+ \(1, 5, 15 min; (\d+) cores\), "
                      r"(\d\d):(\d\d):(\d\d) UTC", line) for line in lines[1:]]
    if not head or len(parts) < 2 or not all(parts):
        raise MissingInput(f"{rel(path)} is not the log bench/run_comparison.sh writes")
    secs = [3600 * int(p.group(4)) + 60 * int(p.group(5)) + int(p.group(6)) for p in parts]
    span = (secs[-1] - secs[0]) % 86400
    during = [float(p.group(2)) for p in parts[1:]]
    return {
        "build": head.group(1),
        "commit": head.group(2),
        "duration": f"{span // 60} min {span % 60} s",
        "load_start": f"{float(parts[0].group(2)):.1f}",
        "load_during": f"{min(during):.1f}-{max(during):.1f}",
        "cores": parts[0].group(3),
    }


def suite_scale(folder):
    path = folder / "suite_scale.md"
    text = read_text(path)
    rows = re.findall(r"^\| (\w+) \| (\d+) \| (\d+) \| ([\d.]+) \| (\d+) \|$", text, re.M)
    num = r"(\d+(?:\.\d+)?)"
    speed = re.search(rf"Suite speedup on (\d+) jobs: {num} \(parallel efficiency {num}\)", text)
    ratio = re.search(rf"Peak RSS, (\d+) runs over (\d+) runs: {num}", text)
    within = re.search(r"Within (\d+)% \(the target of issue 11\): (\w+)", text)
    load = re.search(rf"Load average at the start: {num}", text)
    if len(rows) != 3 or not (speed and ratio and within and load):
        raise MissingInput(f"{rel(path)} is not the table and lines bench/suite_scale.sh writes")
    (_, n1, j1, w1, m1), (_, _, j2, w2, m2), (_, n2, j3, w3, m3) = rows
    return {
        "scale_small": thousands(n1),
        "scale_large": thousands(n2),
        "rss_small": m2,
        "rss_large": m3,
        "rss_ratio": ratio.group(3),
        "rss_target": f"within {within.group(1)}%: {within.group(2)}",
        "scale_jobs1_s": w1,
        "scale_jobs2_s": w2,
        "scale_speedup": speed.group(2),
        "scale_large_s": w3,
        "scale_load": load.group(1),
    }


# --- time_to_solution/, time_to_solution_before/ ----------------------------------------------

def tts(folder):
    s = read_json(folder / "summary.json")
    by = {(m["group"], m["method"]): m for m in s["methods"]}
    runs = {}
    for f in sorted(folder.glob("runs_*.csv")):
        for r in read_csv(f, ("group", "label", "instance", "repetition", "seed", "cost", "ft", "verified_ft")):
            runs[(r["group"], r["label"], r["instance"], r["repetition"], r["seed"])] = r
    if not runs:
        raise MissingInput(f"{rel(folder)} has no runs_*.csv")
    return s, by, runs


def pick(by, group, method, folder):
    if (group, method) not in by:
        raise MissingInput(f"{rel(folder)}/summary.json has no row of {method} on {group}")
    return by[(group, method)]


def cpu_per_cost(m):
    return 1e3 * m["cpu_ms_median"] / m["cost_median"]


def same_runs(now, before, group, method):
    keys = [k for k in now if k[0] == group and k[1] == method]
    same = sum(k in before and all(now[k].get(c) == before[k].get(c) for c in ("cost", "ft", "verified_ft") + PARAMS)
               for k in keys)
    return same, len(keys)


def tts_section(folder):
    now, now_by, now_runs = tts(folder / "time_to_solution")
    old, old_by, old_runs = tts(folder / "time_to_solution_before")
    shown = [k for k in now_by if k[1].startswith("ipopt.") or k[1] == "portfolio"]
    rows = []
    for g, m in shown:
        n, o = now_by[(g, m)], old_by.get((g, m))
        if o:
            same, total = same_runs(now_runs, old_runs, g, m)
            rows.append([g, m, f"{o['successes']}/{o['runs']}", f"{n['successes']}/{n['runs']}",
                         f"{o['wall_over_target_median']:.2f}", f"{n['wall_over_target_median']:.2f}",
                         f"{cpu_per_cost(o):.0f} -> {cpu_per_cost(n):.0f} us", f"{same}/{total}"])
        else:
            rows.append([g, m, "-", f"{n['successes']}/{n['runs']}", "-", f"{n['wall_over_target_median']:.2f}",
                         f"{cpu_per_cost(n):.0f} us", "-"])
    header = ["group", "method", "success before", "now", "wall / target before", "now",
              "CPU per unit of cost, before -> now", "runs equal to before's (cost, ft, parameters)"]
    text = table(header, rows).replace("|---|---|---|---|---|---|---|---|", "|---|---|---:|---:|---:|---:|---:|---:|")

    def targets_of(method):
        return [v["wall_over_target_median"] for (g, m), v in now_by.items() if m == method]

    def rng(xs):
        return f"{min(xs):.2f}-{max(xs):.2f}"

    groups = ("case_a", "targets")
    here, there = folder / "time_to_solution", folder / "time_to_solution_before"

    others = [v for (g, m), v in now_by.items() if m.split(".")[0] in ("ceres", "nlopt")]
    if not others:
        raise MissingInput("results/performance/time_to_solution/summary.json has no Ceres or NLopt rows")
    others_met = all(v["wall_over_target_median"] <= 1 for v in others)
    ext = [pick(now_by, g, "ipopt.multiple_shooting.extended", here) for g in groups]
    ms = [pick(now_by, g, "ipopt.multiple_shooting", here) for g in groups]
    ext_s, ms_s = sum(v["successes"] for v in ext), sum(v["successes"] for v in ms)
    ipopt_cpu = [cpu_per_cost(v) for (g, m), v in now_by.items() if m.startswith("ipopt.")]
    shoot = [(pick(old_by, g, "ipopt.shooting", there), pick(now_by, g, "ipopt.shooting", here)) for g in groups]
    shoot_same = [same_runs(now_runs, old_runs, g, "ipopt.shooting") for g in groups]
    paired = [same_runs(now_runs, old_runs, g, m) for g, m in now_by if (g, m) in old_by]
    same_all, paired_all = sum(a for a, _ in paired), sum(t for _, t in paired)
    same_text = (f"Every run with a counterpart before ({paired_all}) is the same run, bit for bit\n(the methods' "
                 "paths do not depend on the load)" if same_all == paired_all else
                 f"{same_all} of the {paired_all} runs with a counterpart before are the same run, bit for bit\n(the others "
                 "differ by what changed between the two runs' commits, not by the load)")
    s_same, s_total = sum(a for a, _ in shoot_same), sum(t for _, t in shoot_same)
    shoot_text = (f"Results unchanged bit for bit (the ipopt.shooting runs above: {s_same}/{s_total} with\n   the same "
                  "cost, ft and parameters)" if s_same == s_total else
                  f"Results changed between the two runs: {s_total - s_same} of the {s_total} ipopt.shooting runs "
                  "above differ in cost, ft or parameters (every change between the before run's commit and this "
                  "run's counts, not only this cut)")
    portfolio = [pick(now_by, g, "portfolio", here)["wall_over_target_median"] for g in groups]
    return {
        "tts_repetitions": repetitions(read_json(here / "bench.json"), here / "bench.json"),
        "tts_runs": "/".join(sorted({str(v["runs"]) for v in now_by.values()})),
        "tts_before_load": f"{float(old['load'].split()[0]):.1f}",
        "tts_before_fitness_us": f"{1e6 * old['fitness_cpu_s']:.1f}",
        "tts_load": f"{float(now['load'].split()[0]):.1f}",
        "tts_fitness_us": f"{1e6 * now['fitness_cpu_s']:.1f}",
        "tts_table": text,
        "others_target": rng([v["wall_over_target_median"] for v in others]),
        "others_over_cost": rng([v["wall_over_cost_median"] for v in others]),
        "portfolio_target": " and ".join(f"{x:.2f}" for x in portfolio),
        "others_met": ("by every Ceres and NLopt method" if others_met else
                       "by the Ceres and NLopt methods at or below 1 in time_to_solution/summary.md"),
        "shooting_target": rng(targets_of("ipopt.shooting")),
        "ms_target": rng(targets_of("ipopt.multiple_shooting")),
        "ext_target": rng(targets_of("ipopt.multiple_shooting.extended")),
        "ext_fewer": "fewer" if ext_s < ms_s else ("more" if ext_s > ms_s else "as many"),
        "ext_successes": " + ".join(str(v["successes"]) for v in ext),
        "ms_successes": " + ".join(str(v["successes"]) for v in ms),
        "ipopt_cpu_range": f"{min(ipopt_cpu):.0f}-{max(ipopt_cpu):.0f}",
        "ms_to_ext_target": " and ".join(f"{a['wall_over_target_median']:.2f} -> {b['wall_over_target_median']:.2f}"
                                         for a, b in zip(ms, ext)),
        "shooting_same": shoot_text,
        "tts_same": same_text,
        "shooting_cpu_cut": "\n   and ".join(f"{cpu_per_cost(o):.0f} -> {cpu_per_cost(n):.0f} us "
                                         f"({pct(1 - cpu_per_cost(n) / cpu_per_cost(o))} less)" for o, n in shoot),
    }


# --- ipopt_profile.md, ipopt_profile_before.md -------------------------------------------------

def profile(path):
    """method -> {cost, total_m, k_per_cost, self: {part: (M, share)}, incl: {...}, calls: {...}}."""
    text = read_text(path)
    out = {}
    for sec in re.split(r"^## ", text, flags=re.M)[1:]:
        name, body = sec.split("\n", 1)
        st = re.search(r"cost (\d+) \((\d+) rollouts, (\d+) derivative rollouts\); (\d+) M instructions, "
                       r"(\d+) k per unit of cost", body)
        tables = re.split(r"^\| part \(", body, flags=re.M)[1:]
        calls = re.search(r"System calls of the same solve: (.*)\.", body)
        if not st or len(tables) != 2 or not calls:
            raise MissingInput(f"{rel(path)}: the section {name.strip()} is not what bench/profile_ipopt.sh writes")

        def rows(t):
            return {m.group(1): (float(m.group(2)), float(m.group(3)) / 100)
                    for m in re.finditer(r"^\| (.+?) \| ([\d.]+) \| ([\d.]+)% \|$", t, re.M)}

        out[name.strip()] = {
            "cost": int(st.group(1)), "total_m": int(st.group(4)), "k_per_cost": int(st.group(5)),
            "self": rows(tables[0]), "incl": rows(tables[1]),
            "calls": {k: int(v) for k, v in re.findall(r"(\w+) (\d+)", calls.group(1))},
        }
    label = re.search(r"^\n?(.+?)\. `pendubench solve", text.split("\n", 2)[2], re.M)
    return out, (label.group(1) if label else None)


def profile_section(folder):
    now, _ = profile(folder / "ipopt_profile.md")
    old, label = profile(folder / "ipopt_profile_before.md")
    try:
        s, m, e = now["ipopt.shooting"], now["ipopt.multiple_shooting"], now["ipopt.multiple_shooting.extended"]
        os_, om = old["ipopt.shooting"], old["ipopt.multiple_shooting"]
    except KeyError as k:
        raise MissingInput(f"results/performance/ipopt_profile*.md lack the entry {k}")
    commit = re.search(r"\(([0-9a-f]{7,40})\)", label or "")
    if not label or not commit:
        raise MissingInput("results/performance/ipopt_profile_before.md does not name its build and commit")
    OURS, MUMPS, SAVE = "ours (rollouts, Jacobians, problem, CLI)", "MUMPS calls (dmumps_c)", \
        "of which DMUMPS_COMPUTE_MEMORY_SAVE"
    VER, SETUP, RUN = "CVODES verification (target check and final)", \
        "Ipopt set-up: new application (option registration)", "run contract (search + verification)"

    def share(p, part, kind="incl"):
        return pct(p[kind][part][1], 1)

    def rest_of_mumps(p):
        return pct((p["incl"][MUMPS][0] - p["incl"][SAVE][0]) / p["total_m"], 1)

    ours_per_cost = 1e3 * os_["self"][OURS][0] / os_["cost"]  # k instructions
    e_ours = 1e3 * e["self"][OURS][0] / e["cost"]
    seed = re.search(r"--seed (\d+)", read_text(folder / "ipopt_profile.md"))
    return {
        "profile_seed": seed.group(1) if seed else "?",
        "before_label": label,
        "before_commit": commit.group(1),
        "mumps_before": f"{share(os_, MUMPS)} (ipopt.shooting) and {share(om, MUMPS)} (multiple shooting)",
        "save_of_mumps": " and ".join(pct(p["incl"][SAVE][0] / p["incl"][MUMPS][0]) for p in (os_, om)),
        "rest_of_mumps": " and ".join(rest_of_mumps(p) for p in (os_, om)),
        "ours_before": " and ".join(share(p, OURS, "self") for p in (os_, om)),
        "verify_before": " and ".join(share(p, VER) for p in (os_, om)),
        "setup_share": share(os_, SETUP),
        "setup_m": f"{os_['incl'][SETUP][0]:.1f}",
        "setup_units": f"{1e3 * os_['incl'][SETUP][0] / ours_per_cost:.0f}",
        "ours_per_cost": f"{ours_per_cost:.0f}",
        "brk_before": thousands(os_["calls"]["brk"]),
        "brk_now": thousands(s["calls"]["brk"]),
        "getrusage_before": thousands(os_["calls"]["getrusage"]),
        "getrusage_per_cost": f"{os_['calls']['getrusage'] / os_['cost']:.1f}",
        "ext_mumps": f"{share(m, MUMPS)} -> {share(e, MUMPS)}",
        "ext_k_per_cost": f"{m['k_per_cost']} k -> {e['k_per_cost']} k",
        "ext_getrusage": f"{thousands(m['calls']['getrusage'])} -> {thousands(e['calls']['getrusage'])}",
        "ext_ours": share(e, OURS, "self"),
        "ext_ours_per_cost": f"{e_ours:.0f}",
        "ext_cost": e["cost"],
        "ext_allows": f"{2 * e['cost'] * e_ours / 1e3:.0f}",
        "ext_run": f"{e['incl'][RUN][0]:.0f}",
        "ext_total": e["total_m"],
    }


TARGET_DEFAULT_MEDIAN = TARGET_EVALUATIONS  # issue 25: portfolio's median wall, in fitness evaluations
TARGET_DEFAULT_P90 = 3000  # and its 90th percentile


def default_section(folder):
    here = folder / "time_to_solution"
    _, by, _ = tts(here)
    groups = ("case_a", "targets")
    rows, missed = [], []
    for g in groups:
        p = pick(by, g, "portfolio", here)
        med, p90 = p["wall_fitness_median"], p["wall_fitness_p90"]
        ok_med, ok_p90 = med <= TARGET_DEFAULT_MEDIAN, p90 <= TARGET_DEFAULT_P90
        missed += [f"the median on {g}"] * (not ok_med) + [f"the 90th percentile on {g}"] * (not ok_p90)
        rows.append([g, "portfolio", f"{p['successes']}/{p['runs']}", f"{p['wall_ms_median']:.1f}", f"{p['wall_ms_p90']:.1f}",
                     f"{med:.0f} ({'met' if ok_med else 'missed'})", f"{p90:.0f} ({'met' if ok_p90 else 'missed'})",
                     f"{1e3 * p['wall_ms_median'] / p['cost_median']:.1f}"])
        for m in ("ceres.lm.multiple_shooting", "ipopt.multiple_shooting"):
            v = pick(by, g, m, here)
            rows.append([g, m, f"{v['successes']}/{v['runs']}", f"{v['wall_ms_median']:.1f}", f"{v['wall_ms_p90']:.1f}",
                         f"{v['wall_fitness_median']:.0f}", f"{v['wall_fitness_p90']:.0f}",
                         f"{1e3 * v['wall_ms_median'] / v['cost_median']:.1f}"])
    header = ["group", "method", "success", "median wall ms", "p90 wall ms", "median in fitness evals",
              "p90 in fitness evals", "median wall / median cost, us"]
    text = table(header, rows).replace("|---|---|---|---|---|---|---|---|", "|---|---|---:|---:|---:|---:|---:|---:|")
    verdict = ("Both targets are met on both groups." if not missed else
               "Missed: " + ", ".join(missed) + " (in fitness evaluations of the same run).")
    return {"default_table": text, "default_verdict": verdict, "default_median_target": f"{TARGET_DEFAULT_MEDIAN:,}".replace(",", " "),
            "default_p90_target": f"{TARGET_DEFAULT_P90:,}".replace(",", " ")}


def figures(folder):
    c = read_json(folder / "comparison.json")
    scipy = read_json(folder / "scipy.json")
    bench = folder / "bench.json"
    data, b = medians(bench)
    out = {"repetitions": repetitions(data, bench), "scipy_target_err": short(scipy["target_err"])}
    for part in (scheme_section(b, bench), verify_section(c, folder / "comparison.json"),
                 simd_section(c, folder / "comparison.json", b, bench),
                 run_log(folder), suite_scale(folder), tts_section(folder), default_section(folder),
                 profile_section(folder)):
        clash = out.keys() & part.keys()
        if clash:
            raise ValueError(f"performance.py: two parts give {', '.join(sorted(clash))}")
        out.update(part)
    return out

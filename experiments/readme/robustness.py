"""Figures of results/robustness/README.md: Case C as a map, from case_c_map.csv (one CVODES closed
loop per row, written by experiments/plots/case_c_map.py): per controller, disturbance magnitude and
frequency, the error late in the horizon with the observer off and on at the rule's gain, the gains
at which a run converges, and how the observer acts after tf. Then which optimizer's solutions are
robust, from by_optimizer.csv (experiments/plots/robust_solutions.py) and the study it aggregates,
comparison_cases/ (`pendubench robustness`: its manifest.json and summary.csv)."""
import re

from common import MissingInput, read_csv, read_json, table

CONVERGED_RAD = 0.01  # "converged": the largest angle error over the late window below this
HELD = 0.01  # an observer-on run "holds" its offset: the late error within this fraction of the one after tf
# The largest angle error over the last 0.5 s of the 3 s horizon (the window the template names).
LATE = "max_angle_error_last_0.5s_rad"
COLUMNS = ("controller", "magnitude", "omega_rad_s", "observer", "gain", "gain_from", "max_angle_error_after_tf_rad",
           "angle_error_at_horizon_rad", LATE, "converged")


def load(folder):
    """The rows of case_c_map.csv with numbers as floats and flags as booleans."""
    rows = read_csv(folder / "case_c_map.csv", COLUMNS)
    for r in rows:
        for k in ("magnitude", "omega_rad_s", "max_angle_error_after_tf_rad", "angle_error_at_horizon_rad", LATE):
            r[k] = float(r[k])
        r["gain"] = float(r["gain"]) if r["gain"] else None
        r["converged"] = r["converged"] == "1"
        r["rule"] = r["gain_from"].startswith("rule")
        if r["converged"] != (r[LATE] < CONVERGED_RAD):
            raise MissingInput(f"results/robustness/case_c_map.csv: a run's converged flag disagrees with its {LATE} "
                               f"against {CONVERGED_RAD} rad, the threshold the README states")
    return rows


def robust_solutions(folder):
    """The by-optimizer section: the study's set-up from its manifest, the table and the verdicts."""
    study = read_json(folder / "comparison_cases" / "manifest.json")
    if not study.get("complete"):
        raise MissingInput("results/robustness/comparison_cases/manifest.json: the study is not complete")
    rows = read_csv(folder / "by_optimizer.csv", ("case", "label", "setting", "metric", "solutions", "tf_s_median",
                                                  "peak_torque_nm_median", "median", "lo95", "hi95"))
    settings = study["settings"]
    cases = list(dict.fromkeys(r["case"] for r in rows))
    at_tf = [r for r in rows if r["metric"] == "angle_error_tf"]

    def get(case, label, setting):
        return next(r for r in at_tf if (r["case"], r["label"], r["setting"]) == (case, label, setting))

    def cell(r):
        return f"{float(r['median']):.3g} [{float(r['lo95']):.3g}, {float(r['hi95']):.3g}]"

    tables, verdicts = [], []
    for case in cases:
        labels = list(dict.fromkeys(r["label"] for r in at_tf if r["case"] == case))
        lines = []
        for label in labels:
            first = get(case, label, settings[0])
            lines.append([label, first["solutions"], f"{float(first['tf_s_median']):.3f}",
                          f"{float(first['peak_torque_nm_median']):.2f}"]
                         + [cell(get(case, label, s)) for s in settings])
        tables.append(f"{case}:\n\n" + table(["optimizer", "solutions", "tf s", "peak N m"] + settings, lines))
        for setting in settings:
            es = [get(case, label, setting) for label in labels]
            best = min(es, key=lambda e: float(e["median"]))
            worst = max(es, key=lambda e: float(e["median"]))
            apart = float(best["hi95"]) < float(worst["lo95"])
            verdicts.append(f"- {case}, {setting}: most robust {best['label']} ({float(best['median']):.3g} rad), "
                            f"least {worst['label']} ({float(worst['median']):.3g} rad); their intervals "
                            f"{'do not overlap' if apart else 'overlap'}.")
    used = {r["label"] for r in rows}
    return {
        "study_solutions": len(study["solutions"]),
        "study_optimizers": len(used),
        "study_samples": study["samples"],
        "study_relative": f"{100 * study['mismatch_relative']:g}",
        "study_horizon_s": f"{study['horizon_s']:g}",
        "study_loops": study["loops"],
        "study_settings": ", ".join(f"`{s}`" for s in settings),
        "robust_tables": "\n\n".join(tables),
        "robust_verdicts": "\n".join(verdicts),
    }


def figures(folder):
    rows = load(folder)
    late = LATE
    on = [r for r in rows if r["observer"] == "on"]
    off = [r for r in rows if r["observer"] == "off"]
    rules = [r for r in on if r["rule"]]
    given = [r for r in on if not r["rule"]]
    if not rows or not rules:
        raise MissingInput("results/robustness/case_c_map.csv has no observer-on run at the rule's gain")
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    magnitudes = sorted({r["magnitude"] for r in rows})
    omegas = sorted({r["omega_rad_s"] for r in rows})
    gains = sorted({r["gain"] for r in given})
    margin = re.match(r"rule c = (\S+) a3", rules[0]["gain_from"])

    def cell(name, magnitude, omega):
        return [r for r in rows if (r["controller"], r["magnitude"], r["omega_rad_s"]) == (name, magnitude, omega)]

    lines = []
    for name in controllers:
        for magnitude in magnitudes:
            for omega in omegas:
                c = cell(name, magnitude, omega)
                o = [r for r in c if r["observer"] == "off"]
                ru = [r for r in c if r["observer"] == "on" and r["rule"]]
                if len(o) != 1 or len(ru) != 1:
                    raise MissingInput(f"results/robustness/case_c_map.csv: {name}, {magnitude:g} x, omega {omega:g} "
                                       "lacks its observer-off run or its run at the rule's gain")
                conv = sorted(r["gain"] for r in c if r["observer"] == "on" and not r["rule"] and r["converged"])
                lines.append([name, f"{magnitude:g} x, omega {omega:g}", f"{o[0][late]:.3g} rad",
                              f"{ru[0]['gain']:.3g}, {ru[0][late]:.3g} rad",
                              ", ".join(f"{g:g}" for g in conv) or "none"])
    series = {}
    for r in given:
        series.setdefault((r["controller"], r["magnitude"], r["omega_rad_s"]), []).append((r["gain"], r[late]))
    nonmonotone = sum(1 for s in series.values() if min(s, key=lambda p: p[1])[0] < max(g for g, _ in s))
    held = sum(1 for r in on if r[late] >= (1 - HELD) * r["max_angle_error_after_tf_rad"])
    rule_conv = sum(r["converged"] for r in rules)
    return {
        **robust_solutions(folder),
        "rule": f"c = {margin.group(1)} a3 max|q2'|" if margin else rules[0]["gain_from"],
        "converged_rad": f"{CONVERGED_RAD:g}",
        "map": table(["controller", "disturbance", "observer off: error over [2.5, 3] s",
                      "on, rule gain: c, error over [2.5, 3] s",
                      "converged at the gains, of " + ", ".join(f"{g:g}" for g in gains)], lines),
        "off_converged": f"{sum(r['converged'] for r in off)} of {len(off)}",
        "rule_converged": f"{rule_conv} of {len(rules)}",
        "any_converged": f"{sum(r['converged'] for r in on)} of {len(on)}",
        "held": f"{held} of {len(on)}",
        "held_pct": f"{100 * HELD:g}",
        "nonmonotone": f"{nonmonotone} of {len(series)}",
        "verdict": ("The paper's Fig. 5 claim (convergence with the observer) holds at none of the rule's gains here."
                    if rule_conv == 0 else f"At the rule's gain {rule_conv} of {len(rules)} runs converge."),
    }

#!/usr/bin/python3
"""Case C as a map (results/robustness/): the closed loop of the paper's observer (eqs. 20-22) over
disturbance magnitude x observer gain x disturbance frequency, observer off and on, for the printed
solution (eq. 24) and the best verified PSO solution of Case A (results/paper/runs.csv), so a reader
sees where, if anywhere, the paper's Fig. 5 claim (the observer makes the motion converge despite
the disturbance) holds.

The disturbance family is Case C's own, scaled: d1(t) = m (0.2 + 0.1 sin(omega t)) N m from t = 0.
Each point is one CVODES closed-loop run over [0, 3 s] (SteeringProblem.simulate_closed_loop, the
function `pendubench simulate` runs), on a case file that is experiments/cases/case_c.toml with its
[disturbance] and [observer] replaced. Deterministic: no random draw.

    PYTHONPATH=build/python /usr/bin/python3 experiments/plots/case_c_map.py results/robustness

writes case_c_map.csv and case_c_map.png/.pdf there; README.md is made from case_c_map.csv by
/usr/bin/python3 experiments/readme/readme.py results/robustness."""
import csv
import os
import re
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pendubench  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
CASE_C = os.path.join(ROOT, "experiments", "cases", "case_c.toml")
MAGNITUDES = [0.25, 0.5, 1.0, 2.0, 4.0]        # times Case C's d1
OMEGAS = [0.5, 2.0, 8.0]                       # rad/s; Case C's is 2
GAINS = [None, 10.0, 20.0, 50.0, 100.0, 200.0, 400.0]  # None: the rule c = 2 a3 max|q2'|
CONVERGED_RAD = 0.01  # "converges": the largest angle error over the last LATE_S seconds below this
LATE_S = 0.5


def case_text(magnitude, omega, gain):
    """case_c.toml with d1 = magnitude (0.2 + 0.1 sin(omega t)) and the observer's gain."""
    text = open(CASE_C).read()
    text = re.sub(r"\[disturbance\].*?\n\]\n", (
        "[disturbance]\nterms = [\n"
        f"  {{ kind = \"constant\", value = {0.2 * magnitude!r}, start = 0.0 }},\n"
        f"  {{ kind = \"sinusoid\", amplitude = {0.1 * magnitude!r}, omega = {omega!r}, phase = 0.0, start = 0.0 }},\n"
        "]\n"), text, flags=re.S)
    observer = "[observer]\nmargin = 2.0\n" + (f"gain = {gain!r}\n" if gain is not None else "")
    return re.sub(r"\[observer\]\n(?:[a-z_]+ = [^\n]*\n)+", observer, text)


def best_case_a(paper):
    """The verified Case A solution with the smallest verified ft in results/paper/runs.csv."""
    rows = [r for r in csv.DictReader(open(os.path.join(paper, "runs.csv")))
            if r["case"] == "case_a" and r["success"] == "1"]
    best = min(rows, key=lambda r: float(r["verified_ft"]))
    return best, best


def main(out):
    os.makedirs(out, exist_ok=True)
    nominal = pendubench.SteeringProblem(pendubench.load_case(CASE_C))
    best, _ = best_case_a(os.path.join(ROOT, "results", "paper"))
    controllers = {
        "printed": np.array(nominal.case.paper_theta),
        f"best_pso_case_a_seed{best['seed']}_{best['label']}": np.array([float(best[n]) for n in nominal.names]),
    }
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for magnitude in MAGNITUDES:
            for omega in OMEGAS:
                for gain in GAINS:
                    path = os.path.join(tmp, "case.toml")
                    open(path, "w").write(case_text(magnitude, omega, gain))
                    problem = pendubench.SteeringProblem(pendubench.load_case(path))
                    for name, theta in controllers.items():
                        for observer in (False, True):
                            if not observer and gain is not None:
                                continue  # observer off does not depend on the gain
                            run = problem.simulate_closed_loop(theta, observer=observer, horizon=3.0)
                            target = problem.case.target
                            at = run["at_horizon"]
                            end_error = max(abs(at["q1"] - target[0]), abs(at["q2"] - target[1]))
                            late = run["t"] >= 3.0 - LATE_S - 1e-12
                            late_error = float(np.max(np.abs(run["q"][late] - np.asarray(target))))
                            rows.append({
                                "controller": name, "magnitude": magnitude, "omega_rad_s": omega,
                                "observer": "on" if observer else "off",
                                "gain": run["gain"] if observer else "",
                                "gain_from": run["gain_from"] if observer else "",
                                "max_angle_error_after_tf_rad": run["max_angle_error_after_tf"],
                                "angle_error_at_horizon_rad": end_error,
                                "max_angle_error_last_0.5s_rad": late_error,
                                "converged": int(late_error < CONVERGED_RAD),
                            })
    with open(os.path.join(out, "case_c_map.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in rows[rows.index(r)].items()})
    figure(rows, controllers, out)
    print(f"{out}: case_c_map.csv and figures written; README.md is made from them (in results/robustness) by"
          " /usr/bin/python3 experiments/readme/readme.py results/robustness", file=sys.stderr)


def figure(rows, controllers, out):
    fig, axes = plt.subplots(len(controllers), len(OMEGAS), figsize=(5 * len(OMEGAS), 4.2 * len(controllers)),
                             squeeze=False)
    fig.subplots_adjust(wspace=0.35, hspace=0.45)
    labels = ["off"] + ["rule" if g is None else f"{g:g}" for g in GAINS]
    for i, name in enumerate(controllers):
        for j, omega in enumerate(OMEGAS):
            grid = np.full((len(MAGNITUDES), len(labels)), np.nan)
            for r in rows:
                if r["controller"] != name or r["omega_rad_s"] != omega:
                    continue
                col = 0 if r["observer"] == "off" else 1 + (
                    0 if r["gain_from"].startswith("rule") else 1 + [g for g in GAINS if g].index(r["gain"]))
                grid[MAGNITUDES.index(r["magnitude"]), col] = r["max_angle_error_last_0.5s_rad"]
            ax = axes[i][j]
            im = ax.imshow(np.log10(grid), origin="lower", aspect="auto", cmap="viridis", vmin=-4, vmax=0.5)
            ax.set_xticks(range(len(labels)), labels, fontsize=7)
            ax.set_yticks(range(len(MAGNITUDES)), [f"{m:g}" for m in MAGNITUDES])
            ax.set_xlabel("observer gain c")
            ax.set_ylabel("disturbance x Case C's")
            ax.set_title(f"{name.split('_seed')[0]}, omega {omega:g} rad/s", fontsize=9)
    fig.colorbar(im, ax=axes, label="log10 largest angle error over [2.5, 3] s (rad)")
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, f"case_c_map.{ext}"), dpi=120, bbox_inches="tight")
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/robustness")

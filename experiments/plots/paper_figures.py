#!/usr/bin/python3
"""Figures of results/paper/ (the analogues of the paper's Figs. 2-5 and PSO convergence), drawn from
the CSV files `pendubench paper` writes and nothing else. Run with Debian's python3 (matplotlib from
python3-matplotlib):  /usr/bin/python3 experiments/plots/paper_figures.py [results/paper]"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def save(fig, figs, name):
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(figs, f"{name}.{ext}"), dpi=120)
    plt.close(fig)


def final_times(out):
    """tf of each trajectory file (trajectories/tf.csv, written by the paper job)."""
    path = os.path.join(out, "trajectories", "tf.csv")
    if not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        return {r["file"]: float(r["tf_s"]) for r in csv.DictReader(f)}


def mark_tf(axes, tf):
    """A dotted vertical line at tf on every axis (the open-loop torque ends there)."""
    if tf is None:
        return
    for a in axes:
        a.axvline(tf, color="0.3", ls=":", lw=1.0, label=f"tf = {tf:.3f} s" if a is axes[0] else None)


def steering(traj, title, out, name, extra=None, tf=None):
    """Angles, angular velocities and torque over time (Figs. 2 and 3), tf marked."""
    t = read(traj)
    fig, ax = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    ax[0].plot(t["t_s"], t["q1"], label="q1")
    ax[0].plot(t["t_s"], t["q2"], label="q2")
    ax[0].set_ylabel("angle (rad)")
    ax[1].plot(t["t_s"], t["dq1"], label="dq1")
    ax[1].plot(t["t_s"], t["dq2"], label="dq2")
    ax[1].set_ylabel("angular velocity (rad/s)")
    ax[2].plot(t["t_s"], t["tau1_nm"], label="tau1")
    ax[2].set_ylabel("torque (N m)")
    ax[2].set_xlabel("t (s)")
    if extra:
        e = read(extra[0])
        ax[0].plot(e["t_s"], e["q1"], "--", color="C0", alpha=0.6, label="q1 " + extra[1])
        ax[0].plot(e["t_s"], e["q2"], "--", color="C1", alpha=0.6, label="q2 " + extra[1])
        ax[2].plot(e["t_s"], e["tau1_nm"], "--", color="C0", alpha=0.6, label="tau1 " + extra[1])
    mark_tf(ax, tf)
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    ax[0].set_title(title)
    save(fig, out, name)


def closed_loop(out, figs, observer, name, title, tfs):
    """Case C (Figs. 4 and 5): angles, velocities, torque, and on an axis of their own the disturbance
    d1 with its estimate d_hat1; printed and PSO controllers side by side, tf marked."""
    fig, ax = plt.subplots(4, 2, figsize=(10, 9), sharex=True)
    for col, (ctrl, label) in enumerate((("printed", "printed solution (eq. 24)"), ("pso", "PSO solution, LM-refined"))):
        file = f"case_c_{ctrl}_{observer}.csv"
        t = read(os.path.join(out, "trajectories", file))
        ax[0, col].plot(t["t_s"], t["q1"], label="q1")
        ax[0, col].plot(t["t_s"], t["q2"], label="q2")
        ax[0, col].axhline(0.5, color="C0", ls=":", lw=0.8)
        ax[0, col].axhline(-1.0, color="C1", ls=":", lw=0.8)
        ax[0, col].set_ylabel("angle (rad)")
        ax[0, col].set_title(f"{label}, observer {observer}")
        ax[1, col].plot(t["t_s"], t["dq1"], label="dq1")
        ax[1, col].plot(t["t_s"], t["dq2"], label="dq2")
        ax[1, col].set_ylabel("angular velocity (rad/s)")
        ax[2, col].plot(t["t_s"], t["tau1_nm"], label="tau1")
        ax[2, col].set_ylabel("torque (N m)")
        ax[3, col].plot(t["t_s"], t["d1_nm"], color="C3", label="d1")
        if observer == "on":
            ax[3, col].plot(t["t_s"], t["d_hat1_nm"], "--", color="C2", label="d_hat1 (observer)")
        ax[3, col].set_ylabel("disturbance (N m)")
        ax[3, col].set_xlabel("t (s)")
        mark_tf(ax[:, col], tfs.get(file))
        for a in ax[:, col]:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
    fig.suptitle(title)
    save(fig, figs, name)


def convergence(out, figs):
    """Best ft against rollouts: median and quartiles over seeds, log scale (runs.csv names each run's
    case, variant label and seed; trace.csv holds its anytime trace)."""
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        runs = {r["run"]: r for r in csv.DictReader(f)}
    with open(os.path.join(out, "trace.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    groups = {}
    for r in rows:
        run = runs[r["run"]]
        groups.setdefault((run["case"], run["label"]), {}).setdefault(run["seed"], []).append(
            (float(r["rollouts"]), float(r["ft"])))
    for i, ((case, setting), seeds) in enumerate(sorted(groups.items())):
        if setting != "paper" and case != "case_a":
            continue
        hi = max(p[0] for s in seeds.values() for p in s)
        grid = np.unique(np.geomspace(1, max(hi, 2), 200).round())
        curves = []
        for trace in seeds.values():
            x = np.array([p[0] for p in trace])
            y = np.array([p[1] for p in trace])
            # Best-so-far is a step function; runs that stopped at eps0 keep their last value.
            idx = np.searchsorted(x, grid, side="right") - 1
            curves.append(np.where(idx >= 0, y[np.clip(idx, 0, None)], np.nan))
        c = np.array(curves)
        q1, med, q3 = (np.nanpercentile(c, p, axis=0) for p in (25, 50, 75))
        style = "-" if setting == "paper" else ":"
        line, = ax.plot(grid, med, style, label=f"{case} {setting} (n={len(seeds)})")
        if setting == "paper":
            ax.fill_between(grid, q1, q3, color=line.get_color(), alpha=0.2)
    ax.axhline(1e-10, color="k", lw=0.8, ls="--", label="eps0 = 1e-10")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("rollouts")
    ax.set_ylabel("best ft (fast integrator)")
    ax.set_title("PSO convergence: median, quartiles shaded for the paper's settings")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    save(fig, figs, "convergence")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "results/paper"
    figs = os.path.join(out, "figures")
    os.makedirs(figs, exist_ok=True)
    tr = os.path.join(out, "trajectories")
    tfs = final_times(out)
    steering(os.path.join(tr, "case_a_pso.csv"), "Case A (Fig. 2): best PSO solution; dashed: eq. 24", figs,
             "fig2_case_a", (os.path.join(tr, "case_a_printed.csv"), "eq. 24"), tfs.get("case_a_pso.csv"))
    steering(os.path.join(tr, "case_b_pso.csv"), "Case B (Fig. 3): best PSO solution", figs, "fig3_case_b",
             tf=tfs.get("case_b_pso.csv"))
    closed_loop(out, figs, "off", "fig4_case_c_off", "Case C without the observer (Fig. 4)", tfs)
    closed_loop(out, figs, "on", "fig5_case_c_on", "Case C with the observer (Fig. 5)", tfs)
    convergence(out, figs)
    print(f"paper_figures: wrote {figs}")


if __name__ == "__main__":
    main()

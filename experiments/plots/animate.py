#!/usr/bin/python3
"""An animation of a solution: the arm drawn from its CVODES trajectory (any arm: the Pendubot and the
n-link chains), the passive joints marked, the target drawn faint, the torque of each active joint
below. Writes a GIF (matplotlib's Pillow writer; Debian: python3-matplotlib, python3-pil).

    PYTHONPATH=build/python /usr/bin/python3 experiments/plots/animate.py CASE SOLUTION OUT.gif
        [--horizon S] [--fps 25] [--speed 1.0]

CASE is a case file; SOLUTION a solution file written by `pendubench solve` (its [theta] table by
parameter name) or the word `printed` for a case's printed solution (the paper's eq. 24 on Case A).
--horizon S simulates past tf up to S seconds (the arm should stay at the target)."""
import argparse
import math
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

import pendubench  # noqa: E402


def theta_of(problem, solution):
    """The free parameters of a solution file, in the problem's order."""
    with open(solution, "rb") as f:
        values = tomllib.load(f).get("theta", {})
    missing = [n for n in problem.names if n not in values]
    if missing:
        raise ValueError(f"{solution}: [theta] lacks {', '.join(missing)}")
    return np.array([float(values[n]) for n in problem.names])


def joints(q, lengths):
    """x, y of the base and every link's end; q relative angles measured from +y (up)."""
    angle = np.cumsum(q)
    x = np.concatenate([[0.0], np.cumsum(np.asarray(lengths) * np.sin(angle))])
    y = np.concatenate([[0.0], np.cumsum(np.asarray(lengths) * np.cos(angle))])
    return x, y


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("case")
    p.add_argument("solution", help="a solution file, or printed (the case's printed solution)")
    p.add_argument("out", help="the GIF to write")
    p.add_argument("--horizon", type=float, default=0.0)
    p.add_argument("--fps", type=int, default=25)
    p.add_argument("--speed", type=float, default=1.0, help="playback speed (1: real time)")
    a = p.parse_args(argv)
    case = pendubench.load_case(a.case)
    problem = pendubench.SteeringProblem(case)
    theta = np.array(case.paper_theta) if a.solution == "printed" else theta_of(problem, a.solution)
    dt = a.speed / a.fps
    tr = problem.trajectory(theta, reference=True, horizon=a.horizon, sample_dt=dt)
    t, q, tau = tr["t"], tr["q"], tr["tau"]
    lengths = case.length_m
    reach = sum(lengths) * 1.1
    passive = set(case.passive)
    target = np.asarray(case.target)

    fig, (arm, torque) = plt.subplots(2, 1, figsize=(5, 7), gridspec_kw={"height_ratios": [3, 1]})
    arm.set_xlim(-reach, reach)
    arm.set_ylim(-reach, reach)
    arm.set_aspect("equal")
    arm.grid(alpha=0.3)
    tx, ty = joints(target, lengths)
    arm.plot(tx, ty, "-o", color="0.8", lw=4, label="target")
    line, = arm.plot([], [], "-", color="C0", lw=4)
    active_dots, = arm.plot([], [], "o", color="C0", ms=9, label="active joint")
    passive_dots, = arm.plot([], [], "o", color="white", mec="C3", mew=2, ms=9, label="passive joint")
    label = arm.text(0.02, 0.97, "", transform=arm.transAxes, va="top")
    arm.legend(loc="lower right", fontsize=8)
    arm.set_title(f"{case.name}: {case.links} links, passive {', '.join(map(str, sorted(passive)))}")
    active = [j for j in range(case.links) if j + 1 not in passive]
    for j in active:
        torque.plot(t, tau[:, j], label=f"tau{j + 1}")
    tf = 2 * math.pi / problem.full_values(theta)[0]
    torque.axvline(tf, color="k", lw=0.8, ls="--")
    cursor = torque.axvline(0, color="C3", lw=1)
    torque.set_xlabel("t (s)")
    torque.set_ylabel("N m")
    torque.legend(fontsize=8)
    torque.grid(alpha=0.3)

    def draw(k):
        x, y = joints(q[k], lengths)
        line.set_data(x, y)
        act = [i for i in range(case.links) if i + 1 not in passive]
        pas = [i for i in range(case.links) if i + 1 in passive]
        active_dots.set_data(x[act], y[act])
        passive_dots.set_data(x[pas], y[pas])
        label.set_text(f"t = {t[k]:.2f} s" + ("  (after tf)" if t[k] > tf else ""))
        cursor.set_xdata([t[k], t[k]])
        return line, active_dots, passive_dots, label, cursor

    fig.tight_layout()
    animation = FuncAnimation(fig, draw, frames=len(t), blit=True)
    animation.save(a.out, writer=PillowWriter(fps=a.fps))
    print(f"animate: {len(t)} frames ({t[-1]:.2f} s) -> {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/python3
"""Peer baseline: the identical Case A fitness (eq. 19) with scipy.integrate.solve_ivp.

Same model (a = (1.333, 0.333, 0.5), from experiments/cases/case_a.toml: I about the joint, Lc = 0.5),
same torque (eq. 17, D = 4, phi1 = 0), same start, target and betas, at the paper's printed solution
(eq. 24). For RK45 and DOP853 the tolerances are tuned (rtol = atol * 1e2 swept over decades) to the
loosest setting whose terminal error against a tight reference (DOP853, rtol 1e-13, atol 1e-15) is at
most the target (default 1e-7): the accuracy matched to ours. Prints and writes JSON.

Run with Debian's interpreter (python3-scipy): /usr/bin/python3 bench/baselines/scipy_fitness.py
"""
import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

# Case A model (eq. 4 with I about the joint): a1 = I1 + m2 L1^2, a2 = I2, a3 = m2 L1 Lc2.
A1, A2, A3 = 0.333 + 1.0 * 1.0**2, 0.333, 1.0 * 1.0 * 0.5
START = (0.0, 0.0, 0.0, 0.0)
TARGET = (0.5, -1.0)
BETA1 = BETA2 = 1e-3
# Printed solution (eq. 24): w, A1..A4, phi1..phi4 (phi1 = 0 fixed).
W = 4.57
AMP = (3.81, 4.65, 3.84, 0.0)
PHI = (0.0, 4.16, 2.41, 5.71)
TF = 2 * math.pi / W


def torque(t):
    return sum(a * math.sin((i + 1) * W * t + p) for i, (a, p) in enumerate(zip(AMP, PHI)))


def rhs(t, x):
    """x' for M(q) q'' + H(q, q') = (u, 0), eqs. 1-4, closed-form 2x2 inverse (as core/model.h)."""
    q2, dq1, dq2 = x[1], x[2], x[3]
    c2, s2 = math.cos(q2), math.sin(q2)
    m11 = A1 + A2 + 2 * A3 * c2
    m12 = A2 + A3 * c2
    m22 = A2
    h1 = -A3 * s2 * (2 * dq1 * dq2 + dq2 * dq2)
    h2 = A3 * s2 * dq1 * dq1
    b1, b2 = torque(t) - h1, -h2
    inv_det = 1.0 / (m11 * m22 - m12 * m12)
    return [dq1, dq2, (m22 * b1 - m12 * b2) * inv_det, (m11 * b2 - m12 * b1) * inv_det]


def terminal(method, rtol, atol):
    sol = solve_ivp(rhs, (0.0, TF), START, method=method, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method} failed: {sol.message}")
    return sol.y[:, -1], sol.nfev


def fitness(x):
    q1, q2, dq1, dq2 = x
    c2 = math.cos(q2)
    m11, m12, m22 = A1 + A2 + 2 * A3 * c2, A2 + A3 * c2, A2
    energy = 0.5 * (m11 * dq1 * dq1 + 2 * m12 * dq1 * dq2 + m22 * dq2 * dq2)
    return energy + BETA1 * (q1 - TARGET[0]) ** 2 + BETA2 * (q2 - TARGET[1]) ** 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target-err", type=float, default=1e-7, help="terminal error to match (max over x)")
    ap.add_argument("--repetitions", type=int, default=5, help="timing repetitions (median reported)")
    ap.add_argument("--min-time-s", type=float, default=0.5, help="minimum time per repetition")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args()

    ref, _ = terminal("DOP853", 1e-13, 1e-15)
    results = {"python": sys.version.split()[0], "scipy": scipy.__version__, "numpy": np.__version__,
               "reference": {"method": "DOP853", "rtol": 1e-13, "atol": 1e-15, "ft": fitness(ref),
                             "x_tf": list(map(float, ref))},
               "target_err": args.target_err, "methods": {}}
    for method in ("RK45", "DOP853"):
        chosen = None
        for k in range(8, 27):  # rtol 1e-4 .. 1e-13 in half decades, atol two decades below
            rtol, atol = 10.0 ** (-k / 2), 10.0 ** (-k / 2 - 2)
            x, nfev = terminal(method, rtol, atol)
            err = float(np.max(np.abs(x - ref)))
            if err <= args.target_err:
                chosen = (rtol, atol, err, nfev, fitness(x))
                break
        if chosen is None:
            raise RuntimeError(f"{method}: no tolerance met {args.target_err}")
        rtol, atol, err, nfev, ft = chosen
        reps, cpu_reps = [], []
        for _ in range(args.repetitions):
            n, t0, c0 = 0, time.perf_counter(), time.process_time()
            while True:
                terminal(method, rtol, atol)
                n += 1
                dt = time.perf_counter() - t0
                if dt >= args.min_time_s:
                    break
            reps.append(dt / n)
            cpu_reps.append((time.process_time() - c0) / n)
        us = statistics.median(reps) * 1e6
        cpu_us = statistics.median(cpu_reps) * 1e6
        results["methods"][method] = {"rtol": rtol, "atol": atol, "terminal_err": err, "nfev": nfev, "ft": ft,
                                      "us_per_eval": us, "cpu_us_per_eval": cpu_us,
                                      "repetitions_us": [r * 1e6 for r in reps]}
        print(f"scipy {method:7s} rtol={rtol:.1e} atol={atol:.1e}: {us:10.1f} us/eval (cpu {cpu_us:.1f}), "
              f"terminal_err {err:.2e}, nfev {nfev}, ft {ft:.6e}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()

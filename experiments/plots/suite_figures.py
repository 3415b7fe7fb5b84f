#!/usr/bin/env python3
"""Figures of a pendubench report: reads only the CSV files `pendubench report DIR` wrote and
writes DIR/figures/{convergence,ecdf,perf_profile,data_profile}_GROUP.{png,pdf}.

Usage: /usr/bin/python3 experiments/plots/suite_figures.py DIR   (needs matplotlib; Agg backend)
"""
import csv
import math
import os
import re
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    if s in ("", None):
        return math.nan
    return float(s)


def by_group_label(rows):
    out = OrderedDict()
    for r in rows:
        out.setdefault(r["group"], OrderedDict()).setdefault(r["label"], []).append(r)
    return out


def safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


STYLES = ("-", "--", ":", "-.")


def style(k):
    """Colour and line style of the k-th variant: 10 colours, then the next line style."""
    return {"color": plt.cm.tab10(k % 10), "linestyle": STYLES[(k // 10) % len(STYLES)]}


def figure(n):
    """A figure for n variants; with many, wider to leave room for the legend on the right."""
    return plt.subplots(figsize=(6, 4) if n <= 8 else (9, 4.5))


def legend(ax, n):
    if n <= 8:
        ax.legend(fontsize=8)
    else:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)


def save(fig, folder, stem):
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(folder, f"{stem}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    out = os.path.join(d, "figures")
    os.makedirs(out, exist_ok=True)

    for group, labels in by_group_label(read(os.path.join(d, "convergence.csv"))).items():
        fig, ax = figure(len(labels))
        for k, (label, rows) in enumerate(labels.items()):
            x = [num(r["cost"]) for r in rows]
            med = [num(r["ft_median"]) for r in rows]
            q1 = [num(r["ft_q1"]) for r in rows]
            q3 = [num(r["ft_q3"]) for r in rows]
            ax.step(x, med, where="post", label=f"{label} ({rows[0]['runs']} runs)", **style(k))
            ax.fill_between(x, q1, q3, step="post", alpha=0.12 if len(labels) > 8 else 0.2, color=style(k)["color"])
        ax.set(xscale="log", yscale="log", xlabel="rollout cost", ylabel="best ft (median, quartiles)",
               title=f"convergence: {group}")
        legend(ax, len(labels))
        save(fig, out, f"convergence_{safe(group)}")

    for group, labels in by_group_label(read(os.path.join(d, "ecdf.csv"))).items():
        fig, ax = figure(len(labels))
        for k, (label, rows) in enumerate(labels.items()):
            ax.step([num(r["cost"]) for r in rows], [num(r["fraction"]) for r in rows], where="post",
                    label=f"{label} ({rows[0]['runs']} runs, {rows[0]['instances']} inst.)", **style(k))
        ax.set(xscale="log", ylim=(0, 1.02), xlabel="rollout cost",
               ylabel=f"fraction of (run, target) pairs ({rows[0]['targets']} targets)", title=f"ECDF: {group}")
        legend(ax, len(labels))
        save(fig, out, f"ecdf_{safe(group)}")

    for name, xcol, ycol, xlabel in (("perf_profile", "tau", "rho", "performance ratio tau (ERT)"),
                                     ("data_profile", "alpha", "fraction", "cost / (n + 1)")):
        for group, labels in by_group_label(read(os.path.join(d, f"{name}.csv"))).items():
            fig, ax = figure(len(labels))
            for k, (label, rows) in enumerate(labels.items()):
                x = [num(r[xcol]) for r in rows]
                y = [num(r[ycol]) for r in rows]
                if name == "data_profile":
                    x, y = [x[0] if x else 1.0] + x, [0.0] + y
                ax.step(x, y, where="post", label=label, **style(k))
            problems = next(iter(labels.values()))[0]["problems"]
            ax.set(xscale="log", ylim=(0, 1.02), xlabel=xlabel, ylabel=f"fraction of {problems} problems",
                   title=f"{name.replace('_', ' ')}: {group}")
            legend(ax, len(labels))
            save(fig, out, f"{name}_{safe(group)}")


if __name__ == "__main__":
    main()

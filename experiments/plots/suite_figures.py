#!/usr/bin/env python3
"""Figures of a pendubench report: reads only the CSV files `pendubench report DIR` wrote and
writes DIR/figures/{convergence,ecdf,perf_profile,data_profile}_GROUP.{png,pdf}.

With more than eight variants a figure becomes small multiples, one panel per optimizer family (the
paper's PSO, pagmo, NLopt global, NLopt local, gradient-based, constrained, meta), at most eight
series per panel with no repeated colour in a panel, and shared axes. Cost axes mark the budget.

Usage: /usr/bin/python3 experiments/plots/suite_figures.py DIR   (needs matplotlib; Agg backend)
"""
import csv
import json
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


PER_PANEL = 8
FAMILIES = ("paper PSO", "pagmo", "NLopt global", "NLopt local", "gradient-based", "constrained", "meta")


def family(optimizer):
    """The family of a registered optimizer's name, for the panels."""
    if optimizer == "pso":
        return "paper PSO"
    if optimizer.startswith("pagmo."):
        return "pagmo"
    if optimizer.endswith(".eq") or optimizer.startswith(("ipopt.", "nlopt.auglag")):
        return "constrained"
    if optimizer.startswith(("nlopt.gn_", "nlopt.g_", "nlopt.gd_")):
        return "NLopt global"
    if optimizer.startswith("nlopt.ln_"):
        return "NLopt local"
    if optimizer.startswith(("nlopt.ld_", "ceres.")):
        return "gradient-based"
    return "meta"


def style(k):
    """Colour of the k-th series of a panel (at most eight per panel: no colour repeats)."""
    return {"color": plt.cm.tab10(k % 10), "linestyle": "-"}


def panels(labels, optimizer_of):
    """[(title, [label, ...])]: one panel when few, else one per family, split at eight series."""
    labels = list(labels)
    if len(labels) <= PER_PANEL:
        return [("", labels)]
    out = []
    for fam in FAMILIES:
        members = [l for l in labels if family(optimizer_of.get(l, l)) == fam]
        for i in range(0, len(members), PER_PANEL):
            part = members[i:i + PER_PANEL]
            out.append((fam if len(members) <= PER_PANEL else f"{fam} ({i // PER_PANEL + 1})", part))
    return out


def figure(parts):
    """One axis per panel, shared axes, three panels a row."""
    n = len(parts)
    cols = 1 if n == 1 else min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6, 4) if n == 1 else (4.6 * cols, 3.4 * rows),
                             sharex=True, sharey=True, squeeze=False)
    flat = [a for row in axes for a in row]
    for a in flat[n:]:
        a.set_visible(False)
    return fig, flat[:n]


def legend(ax):
    ax.legend(fontsize=7 if ax.get_title() else 8)


def mark_budget(ax, budget):
    if budget:
        ax.axvline(budget, color="0.5", linewidth=0.8, linestyle="--", zorder=0)
        ax.annotate("budget", (budget, 1), xycoords=("data", "axes fraction"), fontsize=7, color="0.4",
                    ha="right", va="top", rotation=90)


def draw(d, out, csv_name, stem, plot, setup, optimizer_of, budget=None):
    """Every group of CSV file csv_name as panels; plot(ax, k, label, rows) draws one series."""
    for group, labels in by_group_label(read(os.path.join(d, csv_name))).items():
        parts = panels(labels, optimizer_of)
        fig, axes = figure(parts)
        for ax, (title, members) in zip(axes, parts):
            for k, label in enumerate(members):
                plot(ax, k, label, labels[label])
            setup(ax, group, labels)
            if title:
                ax.set_title(title, fontsize=9)
            mark_budget(ax, budget)
            legend(ax)
        if len(parts) > 1:
            fig.suptitle(f"{stem.replace('_', ' ')}: {group}")
            for ax in axes:
                ax.label_outer()
        save(fig, out, f"{stem}_{safe(group)}")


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

    optimizer_of = {r["label"]: r["optimizer"] for r in read(os.path.join(d, "summary.csv"))}
    budget = None
    if os.path.exists(os.path.join(d, "manifest.json")):
        with open(os.path.join(d, "manifest.json")) as f:
            budget = json.load(f).get("budget", {}).get("max_cost") or None

    def convergence(ax, k, label, rows):
        x = [num(r["cost"]) for r in rows]
        ax.step(x, [num(r["ft_median"]) for r in rows], where="post", label=f"{label} ({rows[0]['runs']} runs)",
                **style(k))
        ax.fill_between(x, [num(r["ft_q1"]) for r in rows], [num(r["ft_q3"]) for r in rows], step="post", alpha=0.15,
                        color=style(k)["color"])

    def convergence_axes(ax, group, labels):
        ax.set(xscale="log", yscale="log", xlabel="rollout cost", ylabel="best ft (median, quartiles)")
        if not ax.get_title():
            ax.set_title(f"convergence: {group}")

    draw(d, out, "convergence.csv", "convergence", convergence, convergence_axes, optimizer_of, budget)

    def ecdf(ax, k, label, rows):
        ax.step([num(r["cost"]) for r in rows], [num(r["fraction"]) for r in rows], where="post",
                label=f"{label} ({rows[0]['runs']} runs, {rows[0]['instances']} inst.)", **style(k))

    def ecdf_axes(ax, group, labels):
        first = next(iter(labels.values()))[0]
        ax.set(xscale="log", ylim=(0, 1.02), xlabel="rollout cost",
               ylabel=f"fraction of (run, target) pairs ({first['targets']} targets)")
        if not ax.get_title():
            ax.set_title(f"ECDF: {group}")

    draw(d, out, "ecdf.csv", "ecdf", ecdf, ecdf_axes, optimizer_of, budget)

    for name, xcol, ycol, xlabel in (("perf_profile", "tau", "rho", "performance ratio tau (ERT)"),
                                     ("data_profile", "alpha", "fraction", "cost / (n + 1)")):
        def profile(ax, k, label, rows, name=name, xcol=xcol, ycol=ycol):
            x = [num(r[xcol]) for r in rows]
            y = [num(r[ycol]) for r in rows]
            if name == "data_profile":
                x, y = [x[0] if x else 1.0] + x, [0.0] + y
            ax.step(x, y, where="post", label=label, **style(k))

        def profile_axes(ax, group, labels, name=name, xlabel=xlabel):
            problems = next(iter(labels.values()))[0]["problems"]
            ax.set(xscale="log", ylim=(0, 1.02), xlabel=xlabel, ylabel=f"fraction of {problems} problems")
            if not ax.get_title():
                ax.set_title(f"{name.replace('_', ' ')}: {group}")

        draw(d, out, f"{name}.csv", name, profile, profile_axes, optimizer_of)

if __name__ == "__main__":
    main()

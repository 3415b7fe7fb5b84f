#!/usr/bin/env python3
"""Writes results/nlink/README.md from the n-link suite's summary.csv and manifest.json: which
optimizers solve the three-link arm with its middle joint passive and at what cost, and how success
falls with the number of links and with the passive pattern.
Usage: /usr/bin/python3 experiments/plots/nlink_readme.py results/nlink"""
import csv
import json
import sys
from pathlib import Path

PATTERNS = [  # (group, label for the tables)
    ("three_link_passive_last", "3 links, joint 3 passive"),
    ("three_link_passive_middle", "3 links, joint 2 passive"),
    ("three_link_passive_first", "3 links, joint 1 passive"),
    ("four_link_passive_third", "4 links, joint 3 passive"),
]


def main(folder):
    folder = Path(folder)
    rows = list(csv.DictReader(open(folder / "summary.csv")))
    manifest = json.load(open(folder / "manifest.json"))
    by = {(r["group"], r["label"]): r for r in rows}
    labels = list(dict.fromkeys(r["label"] for r in rows))
    suite = manifest.get("suite", {})
    budget = suite.get("budget", {}).get("max_cost", "?") if isinstance(suite, dict) else "?"

    def cell(r):
        if r is None:
            return "-"
        s, n, ert = int(r["successes"]), int(r["runs"]), float(r["ert_cost"])
        return f"{s}/{n} ({ert:.3g})" if ert != float("inf") else f"{s}/{n} (-)"

    out = ["# n-link chains: which optimizers steer a planar arm with any passive joint", ""]
    out += [
        "Every registered optimizer with its default options on planar chains of uniform rods (no",
        "gravity) with one passive joint: three links with the passive joint last, in the middle (the",
        "paper's open problem) and first, and four links with joint 3 passive; per pattern the listed",
        "case and 2 seeded random targets (experiments/suites/nlink.toml). A modest budget of",
        f"{budget} rollouts per run (a Jacobian counts n + 1) and 2 repetitions; success = ft <= 1e-10",
        "re-simulated by CVODES. Regenerate with:",
        "",
        "    build/pendubench run experiments/suites/nlink.toml --jobs 2 --out results/nlink",
        "    build/pendubench report results/nlink",
        "    /usr/bin/python3 experiments/plots/nlink_readme.py results/nlink",
        "",
        f"{manifest.get('completed_runs', manifest.get('total_runs', '?'))} runs; git {str(manifest.get('git', '?'))[:10]}.",
        "",
    ]
    middle = [(l, by.get(("three_link_passive_middle", l))) for l in labels]
    solved = [(l, r) for l, r in middle if r is not None and int(r["successes"]) > 0]
    out += ["## The passive-middle arm", ""]
    if solved:
        solved.sort(key=lambda lr: float(lr[1]["ert_cost"]))
        out += ["Optimizers with at least one verified success (ERT: all runs' cost over the successes):", "",
                "| optimizer | successes / runs | ERT (rollout cost) |", "|---|---|---|"]
        out += [f"| {l} | {r['successes']}/{r['runs']} | {float(r['ert_cost']):.3g} |" for l, r in solved]
    else:
        out += ["No optimizer reached eps0 on the passive-middle arm at this budget."]
    out += ["", "## Success by pattern", "",
            "Successes / runs over all optimizers, and the optimizers with any success:", "",
            "| pattern | successes / runs | optimizers with a success |", "|---|---|---|"]
    for g, name in PATTERNS:
        rs = [by[(g, l)] for l in labels if (g, l) in by]
        s = sum(int(r["successes"]) for r in rs)
        n = sum(int(r["runs"]) for r in rs)
        winners = sum(1 for r in rs if int(r["successes"]) > 0)
        out.append(f"| {name} | {s}/{n} | {winners} of {len(rs)} |")
    out += ["", "## Every optimizer", "", "Successes / runs (ERT in rollout cost; - when none):", "",
            "| optimizer | " + " | ".join(n for _, n in PATTERNS) + " |", "|---|" + "---|" * len(PATTERNS)]
    for l in labels:
        out.append(f"| {l} | " + " | ".join(cell(by.get((g, l))) for g, _ in PATTERNS) + " |")
    out += ["", "Full tables: summary.csv, summary.md, summary.tex; figures in figures/.", ""]
    (folder / "README.md").write_text("\n".join(out))


if __name__ == "__main__":
    main(sys.argv[1])

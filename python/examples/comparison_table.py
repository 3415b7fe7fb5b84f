#!/usr/bin/env python3
"""Rebuilds the comparison table (successes / runs and ERT per optimizer and group) from a run
folder's runs.csv with pandas, and checks it against the folder's summary.csv.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/comparison_table.py results/comparison/cases

ERT (COCO): the rollout cost of all runs over the number of successes (a success: verified ft <= eps0)."""
import math
import sys

import pendubench


def table(runs):
    grouped = runs.groupby(["group", "label"], sort=False)
    out = grouped.agg(runs=("run", "size"), successes=("success", "sum"), cost=("cost", "sum")).reset_index()
    out["ert_cost"] = [c / s if s else math.inf for c, s in zip(out["cost"], out["successes"])]
    return out.drop(columns="cost")


def main(folder):
    ours = table(pendubench.load_runs(folder))
    wide = ours.assign(cell=[f"{s}/{n} ({e:.3g})" if s else f"{s}/{n} (-)"
                             for s, n, e in zip(ours["successes"], ours["runs"], ours["ert_cost"])])
    wide = wide.pivot(index="label", columns="group", values="cell").reindex(ours["label"].unique())
    print(wide.to_markdown() if hasattr(wide, "to_markdown") and _has_tabulate() else wide.to_string())
    summary = pendubench.load_summary(folder).set_index(["group", "label"])
    mismatches = 0
    for row in ours.itertuples():
        s = summary.loc[(row.group, row.label)]
        same = s["successes"] == row.successes and s["runs"] == row.runs and (
            math.isclose(s["ert_cost"], row.ert_cost, rel_tol=1e-9) or s["ert_cost"] == row.ert_cost)
        mismatches += not same
    print(f"\n{len(ours)} cells; {mismatches} differ from {folder}/summary.csv")
    return 1 if mismatches else 0


def _has_tabulate():
    try:
        import tabulate  # noqa: F401
        return True
    except ImportError:
        return False


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))

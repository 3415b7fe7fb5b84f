"""Figures of results/verification/README.md: every committed success re-verified by the verification
pair (reverified.csv and run.json, written by experiments/plots/reverify.py): verdicts before and
after, how far each figure moved in units of eps0, and how far the two figures of each pair lie
apart."""
from collections import Counter

from common import MissingInput, fmt, median, read_csv, read_json, table

COLUMNS = ("folder", "case", "label", "eps0", "recorded_verdict", "recorded_ft", "recorded_ft_check", "ft",
           "ft_check", "verdict")


def largest(rows, a, b):
    """The largest |a - b| / eps0 over the rows, with the row it comes from."""
    row = max(rows, key=lambda r: abs(r[a] - r[b]) / r["eps0"])
    return abs(row[a] - row[b]) / row["eps0"], row


def figures(folder):
    run = read_json(folder / "run.json")
    for key in ("command", "rows_at", "git_commit", "folders", "rows"):
        if key not in run:
            raise MissingInput(f"results/verification/run.json lacks {key}")
    rows = read_csv(folder / "reverified.csv", COLUMNS)
    if len(rows) != run["rows"]:
        raise MissingInput(f"results/verification/reverified.csv has {len(rows)} rows, run.json says {run['rows']}")
    for r in rows:
        for k in ("eps0", "recorded_ft", "recorded_ft_check", "ft", "ft_check"):
            r[k] = float(r[k])
    pairs = Counter((r["recorded_verdict"], r["verdict"]) for r in rows)
    verdict_rows = [[old, new, str(n)] for (old, new), n in sorted(pairs.items())]
    moved = {}
    lines = []
    for name, a, b, what in (
            ("reported", "ft", "recorded_ft", "reported figure: Adams-Moulton now, BDF recorded"),
            ("check", "ft_check", "recorded_ft_check", "check figure: RK78 now, Adams-Moulton recorded"),
            ("pair_new", "ft", "ft_check", "the pair now: Adams-Moulton against RK78"),
            ("pair_old", "recorded_ft", "recorded_ft_check", "the pair recorded: BDF against Adams-Moulton")):
        worst, row = largest(rows, a, b)
        moved[name] = worst
        lines.append([what, fmt(worst), fmt(median([abs(r[a] - r[b]) / r["eps0"] for r in rows])),
                      f"{row['folder']}, {row['case']}, {row['label']}"])
    same = sum(r["ft"] == r["recorded_ft_check"] for r in rows)
    near_rows = [r for r in rows if max(r["ft"], r["ft_check"], r["recorded_ft"], r["recorded_ft_check"]) > 0.99 * r["eps0"]]
    changed = sum(n for (old, new), n in pairs.items() if old != new)
    return {
        "command": run["command"],
        "rows_at": run["rows_at"][:10],
        "git_commit": run["git_commit"][:10],
        "rows": len(rows),
        "folders": len(run["folders"]),
        "folder_list": ", ".join(f"`{f}`" for f in run["folders"]),
        "verdicts": table(["recorded verdict", "verdict now", "runs"], verdict_rows),
        "changed": changed,
        "moved": table(["figure", "largest \\|difference\\| / eps0", "median", "largest at"], lines),
        "same_bits": same,
        "near": len(near_rows),
        "near_changed": sum(r["verdict"] != r["recorded_verdict"] for r in near_rows),
        "ratio": fmt(moved["pair_old"] / moved["pair_new"], 2),
    }

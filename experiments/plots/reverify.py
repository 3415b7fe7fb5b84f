#!/usr/bin/env python3
"""Re-verifies every committed success (and every marginal run) with the current verification pair.

For each runs.csv under the given results folders, as committed at git revision REV (--at; default:
the working tree), each row whose recorded verdict is success or marginal is verified again through
the Python module (Problem.verify: the verification pair of the build the module comes from), on the
instance its suite file poses (the suite file of the working tree, which must have the SHA-256 the
folder's manifest records). The recorded figures (verified_ft, verified_ft_check) are the pair of
the build that made the folder; the new ones are the current pair's. Writes OUT/reverified.csv (one
row per run) and OUT/run.json (the command, the revision, the folders read).

  PYTHONPATH=build/python python3 experiments/plots/reverify.py results --at REV --out results/verification
"""
import argparse
import csv
import hashlib
import io
import json
import os
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

COLUMNS = ["folder", "run", "group", "case", "instance", "label", "eps0", "recorded_verdict",
           "recorded_ft", "recorded_ft_check", "ft", "ft_check", "verdict", "rel_diff_ft",
           "rel_diff_check", "message"]


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def git(*args):
    return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=True).stdout


def read(path, at):
    """A file's text in the working tree (at None) or at a git revision."""
    return path.read_text() if at is None else git("show", f"{at}:{path.relative_to(ROOT)}")


def find_runs(folders, at, out):
    """Every runs.csv under the folders (absolute paths), in the working tree or at the revision."""
    if at is None:
        found = {p.resolve() for f in folders for p in Path(f).rglob("runs.csv")}
    else:
        names = git("ls-tree", "-r", "--name-only", at, "--", *[str(Path(f).resolve().relative_to(ROOT)) for f in folders])
        found = {ROOT / n for n in names.split() if n.endswith("/runs.csv") or n == "runs.csv"}
    return sorted(p for p in found if out not in p.parents)


def folder_rows(runs_csv, at):
    """(folder, suite path, rows to verify) of one runs.csv and its manifest."""
    folder = runs_csv.parent
    manifest = json.loads(read(folder / "manifest.json", at))
    suite = manifest["suite"]["path"]
    sha = hashlib.sha256((ROOT / suite).read_bytes()).hexdigest()
    if sha != manifest["suite"]["sha256"]:
        raise SystemExit(f"{folder.relative_to(ROOT)}/manifest.json: its suite {suite} has changed since the run "
                         f"(SHA-256 {manifest['suite']['sha256'][:12]}..., now {sha[:12]}...)")
    rows = [r for r in csv.DictReader(io.StringIO(read(runs_csv, at))) if r["success"] == "1" or r["marginal"] == "1"]
    return folder, suite, rows


_problems = {}


def verify(task):
    """One row: the current pair's figures for the row's free parameters."""
    import pendubench as pb
    folder, suite, row = task
    key = (suite, row["group"], row["instance"])
    if key not in _problems:
        instances = [i for i in pb.load_suite(str(ROOT / suite)).instances
                     if i.group == row["group"] and str(i.instance) == row["instance"]]
        if len(instances) != 1:
            raise SystemExit(f"{folder}/runs.csv: run {row['run']}: no single instance "
                             f"{row['group']}#{row['instance']} in {suite}")
        _problems[key] = pb.SteeringProblem(instances[0].case)
    p = _problems[key]
    theta = [float(row[name]) for name in p.names]
    rep = p.verify(theta)
    eps0 = float(row["eps0"])
    old_ft, old_check = float(row["verified_ft"]), float(row["verified_ft_check"] or "nan")
    ft, check = float(rep["ft"]), float(rep["ft_check"])
    return {
        "folder": str(folder.relative_to(ROOT)), "run": row["run"], "group": row["group"], "case": row["case"],
        "instance": row["instance"], "label": row["label"], "eps0": row["eps0"],
        "recorded_verdict": "success" if row["success"] == "1" else "marginal",
        "recorded_ft": repr(old_ft), "recorded_ft_check": repr(old_check), "ft": repr(ft), "ft_check": repr(check),
        "verdict": pb.judge(ft, check, eps0) if rep["ok"] else "failure",
        "rel_diff_ft": repr(rel(ft, old_ft)), "rel_diff_check": repr(rel(check, old_check)),
        "message": "" if rep["ok"] else "the reference failed",
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folders", nargs="+", help="results folders to search for runs.csv")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--at", help="git revision to read the folders' runs.csv and manifest.json from")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    out = Path(args.out).resolve()
    at = git("rev-parse", "--verify", args.at + "^{commit}").strip() if args.at else None
    runs = find_runs(args.folders, at, out)
    if not runs:
        raise SystemExit(f"reverify.py: no runs.csv under {', '.join(args.folders)}")
    tasks = []
    for runs_csv in runs:
        folder, suite, rows = folder_rows(runs_csv, at)
        tasks += [(folder, suite, r) for r in rows]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(verify, tasks, chunksize=32))
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / "reverified.csv.tmp"
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        w.writerows(results)
    tmp.replace(out / "reverified.csv")
    import pendubench as pb
    command = "experiments/plots/reverify.py " + " ".join(args.folders) + (f" --at {args.at}" if args.at else "")
    run = {"command": command + f" --out {args.out}", "rows_at": at or "working tree",
           "git_commit": git("rev-parse", "HEAD").strip(), "module": os.path.relpath(pb.__file__, ROOT),
           "folders": [str(p.parent.relative_to(ROOT)) for p in runs], "rows": len(results)}
    (out / "run.json").write_text(json.dumps(run, indent=2) + "\n")
    print(f"reverify.py: {len(results)} runs from {len(runs)} folders -> {out / 'reverified.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

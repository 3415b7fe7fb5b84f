#!/usr/bin/env python3
"""Writes every results/*/README.md from its template and its folder's files: one tool for all.

Usage (from the repository root):
    /usr/bin/python3 experiments/readme/readme.py                  every folder below
    /usr/bin/python3 experiments/readme/readme.py results/nlink    the named folders only
    /usr/bin/python3 experiments/readme/readme.py --check          exit 1 where a README is not its render

Each folder has two files in experiments/readme/: NAME.md, the README's text with {{key}} where a
figure or a table goes, and NAME.py, whose figures(folder) computes every key from the folder's
files only (no solve, no run, no clock, nothing of the machine that renders). A key the template
uses and figures() does not give, or one figures() gives and the template never uses, is an error:
so every number a README states comes from a file beside it, and --check (run by the tests) fails
when a folder's files moved and its README did not."""
import argparse
import difflib
import importlib
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))
from common import MissingInput  # noqa: E402 (the figures modules sit beside this file)

# results folder -> the name of its template (NAME.md) and figures module (NAME.py) here.
FOLDERS = {
    "results/arms": "arms",
    "results/comparison": "comparison",
    "results/nlink": "nlink",
    "results/nlink/free_control": "nlink_free_control",
    "results/optimal_control": "optimal_control",
    "results/paper": "paper",
    "results/performance": "performance",
    "results/portfolio": "portfolio",
    "results/robustness": "robustness",
    "results/sensitivity": "sensitivity",
    "results/verification": "verification",
}

KEY = re.compile(r"\{\{\s*([A-Za-z_][A-Za-z0-9_]*)\s*\}\}")


class ReadmeError(Exception):
    pass


def render(template, figures, where):
    """The template with every {{key}} replaced by str(figures[key]); both sides must match."""
    used = set(KEY.findall(template))
    missing, unused = sorted(used - figures.keys()), sorted(figures.keys() - used)
    if missing:
        raise ReadmeError(f"{where}: the template uses {', '.join(missing)}, which figures() does not give")
    if unused:
        raise ReadmeError(f"{where}: figures() gives {', '.join(unused)}, which the template never uses")
    return KEY.sub(lambda m: str(figures[m.group(1)]), template)


def make(folder):
    """The README text of one registered folder (a path relative to the repository root)."""
    name = FOLDERS[folder]
    module = importlib.import_module(name)
    template = (HERE / f"{name}.md").read_text()
    return render(template, module.figures(ROOT / folder), f"experiments/readme/{name}.md")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folders", nargs="*", help="results folders (default: every one): " + ", ".join(FOLDERS))
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 where a README differs from its render")
    a = ap.parse_args(argv)
    folders = [str(Path(f)).rstrip("/") for f in a.folders] or list(FOLDERS)
    unknown = [f for f in folders if f not in FOLDERS]
    if unknown:
        print(f"readme.py: {', '.join(unknown)}: not a results folder with a README template; allowed: "
              + ", ".join(FOLDERS), file=sys.stderr)
        return 2
    stale = 0
    for folder in folders:
        try:
            text = make(folder)
        except (ReadmeError, MissingInput) as e:
            print(f"readme.py: {e}", file=sys.stderr)
            return 2
        path = ROOT / folder / "README.md"
        if a.check:
            old = path.read_text() if path.is_file() else ""
            if old != text:
                stale += 1
                diff = difflib.unified_diff(old.splitlines(), text.splitlines(), f"{folder}/README.md (committed)",
                                            f"{folder}/README.md (rendered)", lineterm="", n=1)
                print("\n".join(list(diff)[:40]), file=sys.stderr)
        else:
            path.write_text(text)
    if a.check and stale:
        print(f"readme.py: {stale} README(s) differ from their render; run experiments/readme/readme.py", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

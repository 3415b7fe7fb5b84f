"""What the figures modules of experiments/readme share: reading a folder's files with a clear
error when one is missing, and the few ways a number is written in a README."""
import csv
import hashlib
import json
import math
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent  # the repository root: relative suite paths start here


class MissingInput(Exception):
    """A file or column a README needs is not in its folder (the message names both)."""


def rel(path):
    """A path as the READMEs and errors name it: from the repository root."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def read_csv(path, columns=()):
    """The rows of a CSV file as dicts of strings; every named column must be there."""
    path = Path(path)
    if not path.is_file():
        raise MissingInput(f"{rel(path)} is missing (the README is made from it)")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
    if missing:
        raise MissingInput(f"{rel(path)} lacks the column(s) {', '.join(missing)}")
    return rows


def read_json(path):
    path = Path(path)
    if not path.is_file():
        raise MissingInput(f"{rel(path)} is missing (the README is made from it)")
    return json.loads(path.read_text())


def read_text(path):
    path = Path(path)
    if not path.is_file():
        raise MissingInput(f"{rel(path)} is missing (the README is made from it)")
    return path.read_text()


def read_toml(path):
    path = Path(path)
    if not path.is_file():
        raise MissingInput(f"{rel(path)} is missing (the README is made from it)")
    with open(path, "rb") as f:
        return tomllib.load(f)


def run_case_files(manifest):
    """The case files a run folder was made from, path -> parsed TOML: manifest.json's case_files,
    relative to its suite's folder, each checked against the SHA-256 the manifest records (a README
    must describe the files that made the runs, not files edited since)."""
    suite_dir = (ROOT / manifest["suite"]["path"]).parent
    files = {}
    for key, sha in manifest.get("case_files", {}).items():
        path = (suite_dir / key).resolve()
        data = path.read_bytes() if path.is_file() else b""
        if hashlib.sha256(data).hexdigest() != sha:
            raise MissingInput(f"{rel(path)} is not the case file the runs were made from (manifest.json's SHA-256)")
        files[path] = tomllib.loads(data.decode())
    return files


def fmt(x, digits=3):
    """A number to `digits` significant figures; '-' for None, NaN or infinity."""
    return "-" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def median(xs):
    xs = sorted(xs)
    if not xs:
        return None
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


def wilson(k, n, z=1.959964):
    """The Wilson score interval of a success rate k / n at 95%."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def rate(k, n):
    """'k/n = p% [lo, hi]' with the Wilson 95% interval; '-' when n is 0."""
    lo, hi = wilson(k, n)
    return f"{k}/{n} = {100 * k / n:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}]" if n else "-"


def table(header, rows):
    """A Markdown table (no trailing blank line) from a header list and rows of cells."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)

"""Run folders as pandas DataFrames with typed columns: seeds as unsigned 64-bit integers, counts as
nullable integers (empty in a row whose run raised before counting), success as bool, and floats
parsed exactly (the files hold round-trip decimal text).

runs.csv's dtypes come from the schema manifest.json carries ("runs_csv": each column's name and
type, made from the run record's table, experiments/record/run_record.h; docs/file-formats.md);
a folder written before that key falls back to the fixed lists below. trace.csv and the report's
summary.csv (experiments/analysis/report.cc) have fixed columns.

pandas is imported when a loader is called, not with the package: `import pendubench` needs numpy
alone."""
import json
from pathlib import Path

_RUN_INTS = {"run": "int64", "instance": "int64", "repetition": "int64", "seed": "uint64",
             "dimension": "int64", "rollouts": "Int64", "derivative_rollouts": "Int64",
             "cost": "Int64", "backend_code": "Int64"}
_RUN_TEXT = ["suite", "group", "case", "label", "optimizer", "status", "ended_at", "message"]
_TRACE = {"run": "int64", "rollouts": "int64", "derivative_rollouts": "int64", "cost": "int64",
          "ft": "float64", "wall_s": "float64"}
_SUMMARY_TEXT = ["group", "label", "optimizer", "ended_bound_most"]
_SUMMARY_INTS = {"instances": "int64", "runs": "int64", "successes": "int64", "errors": "int64",
                 "seed_independent": "int64"}


def _pandas():
    try:
        import pandas
    except ImportError as e:
        raise ImportError("pendubench's run-folder loaders (load_runs, load_trace, load_summary) need pandas; "
                          "install it (Debian: apt-get install python3-pandas)") from e
    return pandas


def _csv(folder, name):
    path = Path(folder) / name
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not found (expected a run folder written by `pendubench run` "
                                f"or `python3 -m pendubench.suite`)")
    return path


# The run record's column types (experiments/record/run_record.h) as pandas dtypes; flags are
# read as integers and turned into bool.
_SCHEMA_DTYPES = {"integer": "int64", "seed": "uint64", "count": "Int64", "real": "float64", "flag": "int64",
                  "text": "string"}


def _run_schema(folder, header):
    """(dtype per column, text columns, flag columns) from manifest.json's runs_csv, or None."""
    manifest = Path(folder) / "manifest.json"
    if not manifest.is_file():
        return None
    schema = json.loads(manifest.read_text()).get("runs_csv")
    if not schema or [c["name"] for c in schema] != list(header):
        return None
    dtype = {c["name"]: _SCHEMA_DTYPES[c["type"]] for c in schema}
    return (dtype, [c["name"] for c in schema if c["type"] == "text"],
            [c["name"] for c in schema if c["type"] == "flag"])


def load_runs(folder):
    """runs.csv of a run folder: one row per run."""
    pd = _pandas()
    path = _csv(folder, "runs.csv")
    header = pd.read_csv(path, nrows=0).columns
    schema = _run_schema(folder, header)
    if schema:
        dtype, text, flags = schema
    else:  # a folder written before manifest.json carried the schema
        dtype = {c: t for c, t in _RUN_INTS.items() if c in header}
        dtype.update({c: "string" for c in _RUN_TEXT if c in header})
        text = [c for c in _RUN_TEXT if c in header]
        flags = [c for c in ("success", "marginal") if c in header]
        dtype.update({c: "int64" for c in flags})
        dtype.update({c: "float64" for c in header if c not in dtype})
    runs = pd.read_csv(path, dtype=dtype, keep_default_na=False, float_precision="round_trip",
                       na_values={c: [""] for c in header if c not in text})
    for c in flags:
        runs[c] = runs[c].astype("int64").astype(bool)
    for c in text:
        runs[c] = runs[c].fillna("")
    return runs


def load_trace(folder):
    """trace.csv of a run folder: the anytime trace, several rows per run."""
    pd = _pandas()
    return pd.read_csv(_csv(folder, "trace.csv"), dtype=_TRACE, float_precision="round_trip")


def load_summary(folder):
    """summary.csv written by `pendubench report`: one row per (group, label)."""
    pd = _pandas()
    path = _csv(folder, "summary.csv")
    header = pd.read_csv(path, nrows=0).columns
    dtype = {c: "string" for c in _SUMMARY_TEXT}
    dtype.update({c: t for c, t in _SUMMARY_INTS.items() if c in header})
    dtype.update({c: "float64" for c in header if c not in dtype})
    summary = pd.read_csv(path, dtype=dtype, keep_default_na=False, na_values={c: [""] for c in header},
                          float_precision="round_trip")
    if "seed_independent" in summary:  # 1: the variant reads no seed and ran once per instance
        summary["seed_independent"] = summary["seed_independent"].astype("int64").astype(bool)
    return summary

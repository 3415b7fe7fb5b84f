"""Shared set-up for the Python tests: ctest sets PYTHONPATH to build/python and names the CLI binary
and the source tree; run by hand with the same variables."""
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("PENDUBENCH_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = Path(os.environ.get("PENDUBENCH_BINARY", SOURCE / "build" / "pendubench"))
CASE_A = SOURCE / "experiments" / "cases" / "case_a.toml"
SMOKE = SOURCE / "experiments" / "suites" / "smoke.toml"


def cli(*args, check=True):
    """Runs the pendubench binary; returns the completed process."""
    p = subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"pendubench {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


@pytest.fixture(scope="session")
def case_a():
    import pendubench
    return pendubench.load_case(str(CASE_A))


@pytest.fixture(scope="session")
def problem_a(case_a):
    import pendubench
    return pendubench.SteeringProblem(case_a)

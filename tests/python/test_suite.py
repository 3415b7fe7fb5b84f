"""Python optimizers in a suite: the C++ run list, seeds, schema and verification; rows that merge
and report with a C++ run of the same suite file; a failing optimizer is a row, not a crash."""
import os
import subprocess
import sys

import numpy as np
import pytest

import pendubench
import pendubench.suite
from conftest import SMOKE, SOURCE, cli
from optimizers_for_tests import run_sequence, sequence_points

PY_VARIANTS = ["--optimizer", "rs=optimizers_for_tests:random_search",
               "--optimizer", "fail=optimizers_for_tests:failing",
               "--optimizer", "seq=optimizers_for_tests:sequence",
               "--optimizer", "odd=optimizers_for_tests:bad_status"]


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("suite")
    cli("run", SMOKE, "--jobs", "2", "--quiet", "--out", root / "cpp")
    assert pendubench.suite.main([str(SMOKE), *PY_VARIANTS, "--jobs", "2", "--quiet", "--out", str(root / "py")]) == 0
    return root


def test_same_schema_as_the_cpp_runner(folders):
    for name in ("runs.csv", "trace.csv"):
        cpp = (folders / "cpp" / name).read_text().splitlines()[0]
        py = (folders / "py" / name).read_text().splitlines()[0]
        assert cpp == py


def test_run_list_and_seeds_are_the_cpp_runners(folders):
    suite = pendubench.load_suite(str(SMOKE))
    file_runs = len(pendubench.run_list(suite))
    cpp, py = pendubench.load_runs(folders / "cpp"), pendubench.load_runs(folders / "py")
    assert len(cpp) == file_runs and list(cpp["run"]) == list(range(file_runs))
    per_variant = len(suite.instances) * suite.repetitions
    assert list(py["run"]) == list(range(file_runs, file_runs + 4 * per_variant))
    assert py["seed"].dtype == np.uint64
    for frame in (cpp, py):
        for row in frame.itertuples():
            assert row.seed == pendubench.run_seed(suite.name, row.case, row.instance, row.label, row.repetition)
    assert set(py["label"]) == {"rs", "fail", "seq", "odd"}
    assert set(py["optimizer"]) == {f"python:optimizers_for_tests:{f}"
                                    for f in ("random_search", "failing", "sequence", "bad_status")}


def test_budget_and_verification(folders):
    runs = pendubench.load_runs(folders / "py")
    rs = runs[runs["label"] == "rs"]
    # The smoke suite's eps0 is loose (2e-3): random search reaches it on some instances.
    assert rs["status"].isin(["budget_exhausted", "target_reached"]).all()
    spent = rs[rs["status"] == "budget_exhausted"]
    assert len(spent) > 0 and ((spent["cost"] >= 800) & (spent["cost"] < 820)).all()  # a batch of 20 may cross
    reached = rs[rs["status"] == "target_reached"]
    assert (reached["ft"] <= reached["eps0"]).all() and (reached["cost"] < 820).all()
    assert rs["verified_ft"].notna().all() and (rs["verified_ft"] > 0).all()
    assert (rs["success"] == (rs["verified_ft"] <= rs["eps0"])).all()


def test_a_failing_optimizer_is_a_row(folders):
    runs = pendubench.load_runs(folders / "py")
    fail = runs[runs["label"] == "fail"]
    assert len(fail) == 8
    assert (fail["status"] == "backend_error").all()
    assert fail["message"].str.contains("python ValueError: deliberate failure").all()
    assert (fail["rollouts"] == 2).all() and fail["verified_ft"].notna().all()
    odd = runs[runs["label"] == "odd"]
    assert (odd["status"] == "backend_error").all()
    assert odd["message"].str.contains("unknown status 'splendid'").all()


def test_counts_equal_the_same_evaluations_on_a_python_objective(folders):
    runs = pendubench.load_runs(folders / "py")
    trace = pendubench.load_trace(folders / "py")
    seq = runs[runs["label"] == "seq"]
    assert (seq["status"] == "stalled").all() and (seq["message"] == "sequence done").all()
    assert (seq["backend_code"] == 7).all()
    suite = pendubench.load_suite(str(SMOKE))
    for row in seq.itertuples():
        inst = next(i for i in suite.instances if i.family == row.case and i.instance == row.instance)
        problem = pendubench.SteeringProblem(inst.case)
        objective = pendubench.Objective(problem, max_cost=suite.max_cost, target_ft=inst.case.eps0)
        run_sequence(objective, sequence_points(problem.bounds, row.seed))
        assert (row.rollouts, row.derivative_rollouts, row.cost) == (
            objective.rollouts, objective.derivative_rollouts, objective.cost)
        assert row.ft == objective.best_ft
        t = trace[trace["run"] == row.run]
        ours = objective.trace
        # The runner closes the trace with a point at the final cost.
        assert list(t["cost"])[:len(ours["cost"])] == list(ours["cost"])
        assert list(t["ft"])[:len(ours["ft"])] == list(ours["ft"])
        assert t["cost"].iloc[-1] == objective.cost


def test_merge_and_report_take_the_python_rows(folders):
    cli("merge", folders / "cpp", folders / "py", "--out", folders / "merged")
    cli("report", folders / "merged", "--no-figures")
    merged = pendubench.load_runs(folders / "merged")
    assert len(merged) == 16 + 32
    summary = pendubench.load_summary(folders / "merged")
    assert {"pso", "pso-reflect", "rs", "seq"} <= set(summary["label"])
    assert summary["runs"].dtype == np.int64
    rs = summary[summary["label"] == "rs"]
    assert rs["runs"].sum() == 8
    example = subprocess.run([sys.executable, str(SOURCE / "python" / "examples" / "comparison_table.py"),
                              str(folders / "merged")], capture_output=True, text=True,
                             env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert example.returncode == 0, example.stdout + example.stderr
    assert "0 differ from" in example.stdout


def test_resume_runs_nothing_twice(folders):
    before = (folders / "py" / "runs.csv").read_text()
    assert pendubench.suite.main([str(SMOKE), *PY_VARIANTS, "--quiet", "--resume", "--out", str(folders / "py")]) == 0
    assert (folders / "py" / "runs.csv").read_text() == before
    # Another set of optimizers is another run list: resuming with it is refused.
    assert pendubench.suite.main([str(SMOKE), "--optimizer", "rs=optimizers_for_tests:random_search", "--quiet",
                                  "--resume", "--out", str(folders / "py")]) == 2


def test_local_methods_start_from_the_runs_seeded_point(tmp_path):
    args = [str(SMOKE), "--optimizer", "st=optimizers_for_tests:start_recorder",
            "--optimizer", "none=optimizers_for_tests:no_start", "--quiet", "--out", str(tmp_path / "a")]
    assert pendubench.suite.main(args) == 0
    runs = pendubench.load_runs(tmp_path / "a")
    suite = pendubench.load_suite(str(SMOKE))
    local = runs[runs["label"] == "st"]
    for row in local.itertuples():
        inst = next(i for i in suite.instances if i.family == row.case and i.instance == row.instance)
        start = [float(v) for v in row.message.split(" ", 1)[1].split(",")]
        # The C++ run contract's start (DrawUniformStart of the run's seed), exactly.
        assert start == list(pendubench.draw_uniform_start(row.seed, pendubench.SteeringProblem(inst.case)))
    assert local["message"].nunique() == len(local)  # every run its own start
    assert (runs[runs["label"] == "none"]["message"] == "start None").all()  # a global method gets none


@pytest.mark.parametrize("optimizer,message", [
    ("x=no_such_module_here:f", "no_such_module_here"),
    ("pso=optimizers_for_tests:failing", "the label is taken"),
    ("x=optimizers_for_tests", "expected LABEL=MODULE:FUNCTION"),
])
def test_bad_input_exits_2(tmp_path, optimizer, message):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    p = subprocess.run([sys.executable, "-m", "pendubench.suite", str(SMOKE), "--optimizer", optimizer,
                        "--out", str(tmp_path / "out")], capture_output=True, text=True, env=env)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert not (tmp_path / "out").exists()  # refused before any work


def test_a_suite_instance_is_reachable_by_name():
    suite = pendubench.load_suite(str(SMOKE))
    inst = [i for i in suite.instances if i.name == "targets#2"][0]
    case = pendubench.load_instance(str(SMOKE), "targets#2")
    assert case.name == "targets#2"
    assert list(case.target) == list(inst.case.target)
    resolved = inst.resolved
    assert resolved["name"] == "targets#2" and resolved["group"] == "targets"
    assert resolved["target_q"] == list(inst.case.target)
    assert len(resolved["sha256"]) == 64
    with pytest.raises(ValueError, match="no such instance; the suite has case_a, case_b, targets#1..#2"):
        pendubench.load_instance(str(SMOKE), "targets#9")

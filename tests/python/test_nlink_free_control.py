"""experiments/plots/nlink_free_control.py: a verified free-control optimum on a chain lies below a
verified Fourier solution's effort at the same tf, the rows say what was solved, and the classes
follow the rule (Fourier success first, then any verified free solve, else neither)."""
import importlib.util
import math
import tomllib

import pandas as pd

import pendubench
from conftest import SOURCE

CASE = SOURCE / "experiments" / "cases" / "three_link_passive_last.toml"
SOLUTION = SOURCE / "results" / "nlink" / "solutions" / "three_link_passive_last.toml"


def load_script():
    spec = importlib.util.spec_from_file_location("nlink_free_control",
                                                  SOURCE / "experiments" / "plots" / "nlink_free_control.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fourier_solution():
    """The committed verified Fourier solution of the case: (theta in the case's order, report)."""
    case = pendubench.load_case(str(CASE))
    problem = pendubench.SteeringProblem(case)
    theta_by_name = tomllib.loads(SOLUTION.read_text())["theta"]
    theta = [theta_by_name[n] for n in problem.names]
    return theta, problem.verify(theta), problem.eps0


def test_free_optimum_below_a_verified_fourier_solution():
    fc = load_script()
    theta, fourier, eps0 = fourier_solution()
    assert fourier["ft"] <= eps0  # a verified Fourier solution: the comparison's reference
    base = fc.base_job(CASE, "", "three_link_passive_last", 3, [3])
    job = {**base, "tf_from": "fourier", "tf_s": fourier["tf_s"], "fourier_run": 7, "fourier_optimizer": "x",
           "fourier_effort": fourier["effort"], "source": "fourier", "theta": theta, "fallback": False}
    rows = fc.solve(job, 100, 800)  # verifies at 800 intervals (refined from 100)
    assert len(rows) == 1
    r = rows[0]
    assert r["success"] and r["ipopt_converged"]
    assert max(r["verified_ft"], r["verified_ft_check"]) <= eps0
    assert r["tf_s"] == fourier["tf_s"] and r["pattern"] == "3 links, passive 3"
    assert 0 < r["effort"] < fourier["effort"]
    assert r["ratio"] == fourier["effort"] / r["effort"] and r["ratio"] > 1
    assert list(r) == [c for c in fc.COLUMNS if c != "timeout_s"]  # main adds the --timeout in force


def test_failed_effort_solve_falls_back_to_feasibility():
    fc = load_script()
    base = fc.base_job(CASE, "", "three_link_passive_last", 3, [3])
    # 4 intervals and no refinement: Ipopt may converge, but the torque cannot verify at eps0.
    job = {**base, "tf_from": "w_lower", "tf_s": math.pi, "fourier_run": -1, "fourier_optimizer": "",
           "fourier_effort": math.nan, "source": "straight", "theta": None, "fallback": True}
    rows = fc.solve(job, 4, 4)
    assert [r["objective"] for r in rows] == ["effort", "feasible"]
    assert not rows[0]["success"] and math.isnan(rows[0]["ratio"])
    assert all(math.isnan(r["ratio"]) for r in rows)


def synthetic():
    def row(instance, group, tf_from, source, objective, success, effort, fe=math.nan):
        return {"instance": instance, "group": group, "pattern": group, "tf_from": tf_from, "tf_s": 1.0,
                "source": source, "objective": objective, "success": success, "effort": effort,
                "fourier_effort": fe, "knots": 30, "max_knots": 120, "timeout_s": 0.0,
                "ipopt_status": "Solve_Succeeded", "intervals": 30, "verified_ft": 1e-12,
                "verified_ft_check": 1e-12, "ratio": fe / effort if success and not math.isnan(fe) else math.nan,
                "timing_wall_s": 0.1}
    rows = pd.DataFrame([
        row("a", "g1", "fourier", "fourier", "effort", True, 10.0, 40.0),
        row("a", "g1", "fourier", "straight", "effort", True, 8.0, 40.0),
        row("a", "g1", "w_mid", "straight", "effort", False, 5.0),
        row("a", "g1", "w_mid", "straight", "feasible", False, 6.0),
        row("b", "g1", "w_mid", "straight", "effort", False, 5.0),
        row("b", "g1", "w_mid", "straight", "feasible", True, 6.0),
        row("c", "g2", "w_mid", "straight", "effort", False, 5.0),
        row("c", "g2", "w_mid", "straight", "feasible", False, 6.0),
    ])
    facts = pd.DataFrame([
        {"instance": "a", "group": "g1", "pattern": "g1", "runs": 3, "fourier_successes": 2, "fourier_run": 1,
         "fourier_optimizer": "x", "fourier_tf_s": 1.0, "fourier_effort": 40.0},
        {"instance": "b", "group": "g1", "pattern": "g1", "runs": 3, "fourier_successes": 0, "fourier_run": -1,
         "fourier_optimizer": "", "fourier_tf_s": math.nan, "fourier_effort": math.nan},
        {"instance": "c", "group": "g2", "pattern": "g2", "runs": 3, "fourier_successes": 0, "fourier_run": -1,
         "fourier_optimizer": "", "fourier_tf_s": math.nan, "fourier_effort": math.nan},
    ])
    return rows, facts


def test_classes_and_summary_on_synthetic_rows(tmp_path):
    fc = load_script()
    rows, facts = synthetic()
    inst = fc.instances_table(rows, facts).set_index("instance")
    assert inst.loc["a", "class"] == fc.SOLVED
    assert inst.loc["b", "class"] == fc.FREE_ONLY  # the feasibility fallback verified
    assert inst.loc["c", "class"] == fc.NEITHER
    assert inst.loc["a", "ratio"] == 40.0 / 8.0  # the lowest verified free effort at the Fourier tf
    assert inst.loc["a", "free_effort_warm"] == 10.0
    assert math.isnan(inst.loc["b", "ratio"])
    # A Fourier success decides the class whatever the free rows say.
    assert fc.classify(1, rows.iloc[0:0]) == fc.SOLVED
    assert fc.classify(0, rows[rows.instance == "c"]) == fc.NEITHER
    summary = fc.summarise(fc.instances_table(rows, facts)).set_index("group")
    assert summary.loc["g1", ["instances", "solved_by_fourier", "free_control_only", "neither"]].tolist() == [2, 1, 1, 0]
    assert summary.loc["all", ["instances", "solved_by_fourier", "free_control_only", "neither", "ratios"]].tolist() == [3, 1, 1, 1, 1]
    # The generated README starts with the command that regenerates it, and is the same twice.
    fc.write_tables(tmp_path, rows, facts, tmp_path, 1)
    text = (tmp_path / "README.md").read_text()
    assert "experiments/plots/nlink_free_control.py" in text.split("\n## ")[0]
    assert "--knots 30 --max-knots 120 --timeout 0" in text
    fc.write_tables(tmp_path, rows, facts, tmp_path, 1)
    assert (tmp_path / "README.md").read_text() == text
    assert (tmp_path / "summary.tex").read_text().startswith("\\begin{tabular}")


def test_a_solve_past_the_timeout_is_recorded_not_dropped():
    fc = load_script()
    base = fc.base_job(CASE, "", "three_link_passive_last", 3, [3])
    job = {**base, "tf_from": "w_lower", "tf_s": math.pi, "fourier_run": -1, "fourier_optimizer": "",
           "fourier_effort": math.nan, "source": "straight", "theta": None, "fallback": True}
    [rows] = fc.run_all([(job, 100, 800)], 1, 0.3)  # the solve takes seconds: stopped in its first
    assert [(r["objective"], r["ipopt_status"], r["success"]) for r in rows] == [("effort", "timeout", False)]
    assert math.isnan(rows[0]["verified_ft"]) and list(rows[0]) == [c for c in fc.COLUMNS if c != "timeout_s"]


def test_only_selects_committed_and_unsolved_instances():
    fc = load_script()
    assert fc.selected("all", 3, 5)
    assert fc.selected("committed", 0, 5) and not fc.selected("committed", 3, 0)
    assert fc.selected("unsolved", 3, 0) and not fc.selected("unsolved", 0, 2)
    assert fc.selected("committed+unsolved", 0, 2) and fc.selected("committed+unsolved", 4, 0)
    assert not fc.selected("committed+unsolved", 4, 1)

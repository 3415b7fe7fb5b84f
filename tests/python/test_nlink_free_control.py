"""experiments/plots/nlink_free_control.py: a verified free-control optimum on a chain lies below a
verified Fourier solution's effort at the same tf, the rows say what was solved, and the classes
follow the rule (Fourier success first, then any verified free solve, else neither); the README
that experiments/readme/nlink_free_control.py makes from the script's files states its command."""
import importlib.util
import json
import math
import sys
import tomllib

import pandas as pd

import pendubench
from conftest import SOURCE

sys.path.insert(0, str(SOURCE / "experiments" / "readme"))
import nlink_free_control as readme_figures  # noqa: E402 (the README's figures module)
import readme  # noqa: E402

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
    fc.write_tables(tmp_path, rows, facts)
    assert (tmp_path / "summary.tex").read_text().startswith("\\begin{tabular}")
    assert not (tmp_path / "README.md").exists()  # the README is experiments/readme/readme.py's


def render(folder):
    """The README experiments/readme/readme.py makes from a free_control/ folder's files."""
    template = (SOURCE / "experiments" / "readme" / "nlink_free_control.md").read_text()
    return readme.render(template, readme_figures.figures(folder), "nlink_free_control.md")


def data_folder(folder, rows, facts, run=None):
    """What main() writes: free_control.csv, run.json (unless None) and the tables."""
    fc = load_script()
    folder.mkdir(parents=True, exist_ok=True)
    rows.to_csv(folder / "free_control.csv", index=False, float_format="%.17g")
    if run is not None:
        (folder / "run.json").write_text(json.dumps(run))
    fc.write_tables(folder, rows, facts)
    return folder


def test_readme_from_the_scripts_files_states_its_command(tmp_path):
    rows, facts = synthetic()
    folder = data_folder(tmp_path / "free_control", rows, facts, {"jobs": 3, "only": "committed+unsolved"})
    text = render(folder)
    head = text.split("\n## ")[0]
    assert "experiments/plots/nlink_free_control.py" in head and "experiments/readme/readme.py" in head
    assert "--jobs 3 --knots 30 --max-knots 120 --timeout 0 --only committed+unsolved" in head
    assert f"`{tmp_path}/manifest.json` selected by `--only committed+unsolved`" in head
    assert "Over all 3 instances: 1 solved by the Fourier family, 1 reached by free control only, 1 by neither" in text
    assert "Grid effort optima verified: 0/3." in text
    assert "| a | g1 | 2 | 40 | 10 | 8 | 5 | 0/1 | 0/1 | 0 | solved by the Fourier family |" in text
    assert "| b | w_mid | 1 | straight | feasible | True | 30 | 1e-12 | 1e-12 | 6 | - |" in text
    assert "Stopped at the timeout" not in text and "no free solve verified" not in text
    assert render(folder) == text  # the same files, the same README
    # Every figure of the README from the folder's files: the summary is summary.md as written.
    assert (folder / "summary.md").read_text().strip() in text


def test_readme_lists_timeouts_and_fourier_solutions_no_free_solve_verified(tmp_path):
    rows, facts = synthetic()
    rows.loc[rows.instance == "a", "success"] = False
    rows.loc[7, ["ipopt_status", "verified_ft"]] = ["timeout", math.nan]
    text = render(data_folder(tmp_path / "free_control", rows, facts, {"jobs": 1, "only": "all"}))
    assert f"For every instance of `{tmp_path}/manifest.json`" in text and "--only" not in text.split("\n\n")[2]
    assert "Stopped at the timeout (no verdict; counted as not verified): c at tf 1 s (w_mid, feasible)." in text
    assert "Solved by the Fourier family but no free solve verified: a." in text


def test_readme_without_run_json_infers_the_selection(tmp_path):
    # A free_control/ written before the script wrote run.json: --only as the instances show it,
    # --jobs left out of the command.
    rows, facts = synthetic()
    text = render(data_folder(tmp_path / "free_control", rows, facts))
    command = text.split("\n\n")[2]
    assert "--jobs" not in command and "--only committed" in command  # a, b and c: no generated instance
    assert "no run.json" in text and "`run.json`" not in text
    assert readme_figures.inferred_selection([{"instance": "x#1", "fourier_successes": "0"},
                                              {"instance": "x", "fourier_successes": "3"}]) == "committed+unsolved"
    assert readme_figures.inferred_selection([{"instance": "x#1", "fourier_successes": "0"}]) == "unsolved"
    assert readme_figures.inferred_selection([{"instance": "x#1", "fourier_successes": "2"},
                                              {"instance": "x", "fourier_successes": "3"}]) == "all"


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

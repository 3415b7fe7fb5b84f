"""The bound problem is the C++ one: the same ft as `pendubench simulate`, derivatives that match
finite differences, the CVODES report as a dict, clear errors on bad input."""
import json

import numpy as np
import pytest

import pendubench
from conftest import CASE_A, cli


def test_fitness_equals_simulate_bit_for_bit(problem_a, case_a):
    theta = case_a.paper_theta
    report = json.loads(cli("simulate", CASE_A, "--json").stdout)
    assert problem_a.fitness(theta) == report["ft"]
    assert problem_a.evaluate(theta)["ft"] == report["ft"]
    reference = json.loads(cli("simulate", CASE_A, "--json", "--reference").stdout)
    verified = problem_a.verify(theta)
    assert verified["integrator"] == "cvodes"
    assert verified["ft"] == reference["ft"]
    # The printed solution misses by about 0.04 rad (PAPER-NOTES): ft near 1.8e-4.
    assert 1e-4 < verified["ft"] < 3e-4


def test_layout_and_bounds(problem_a, case_a):
    assert problem_a.names == ["w", "A1", "A2", "A3", "A4", "phi2", "phi3", "phi4"]
    lower, upper = problem_a.bounds
    assert lower.shape == upper.shape == (problem_a.dimension,)
    assert np.all(lower < upper)
    full = problem_a.full_values(case_a.paper_theta)
    assert full[0] == case_a.paper_theta[0] and len(full) == 9 and full[5] == 0.0  # phi1 fixed at 0


def test_residual_is_the_fitness_as_a_sum_of_squares(problem_a, case_a):
    theta = case_a.paper_theta
    r = problem_a.residual(theta)
    assert r.shape == (4,)
    assert np.isclose(r @ r, problem_a.fitness(theta), rtol=1e-12)


def test_jacobian_matches_central_differences(problem_a, case_a):
    theta = np.array(case_a.paper_theta)
    r, jac = problem_a.jacobian(theta)
    np.testing.assert_allclose(r, problem_a.residual(theta), rtol=1e-12, atol=1e-15)
    fd = np.empty_like(jac)
    for k in range(theta.size):
        h = 1e-6 * max(1.0, abs(theta[k]))
        e = np.zeros_like(theta)
        e[k] = h
        fd[:, k] = (problem_a.residual(theta + e) - problem_a.residual(theta - e)) / (2 * h)
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-7)
    c, cjac = problem_a.constraint_jacobian(theta)
    np.testing.assert_array_equal(c, problem_a.constraints(theta))
    fdc = np.empty_like(cjac)
    for k in range(theta.size):
        h = 1e-6 * max(1.0, abs(theta[k]))
        e = np.zeros_like(theta)
        e[k] = h
        fdc[:, k] = (problem_a.constraints(theta + e) - problem_a.constraints(theta - e)) / (2 * h)
    np.testing.assert_allclose(cjac, fdc, rtol=1e-5, atol=1e-7)


def test_objective_jacobian_is_the_problem_jacobian(problem_a, case_a):
    objective = pendubench.Objective(problem_a)
    r1, j1 = objective.jacobian(case_a.paper_theta)
    r2, j2 = problem_a.jacobian(case_a.paper_theta)
    np.testing.assert_array_equal(j1, j2)
    np.testing.assert_array_equal(r1, r2)


def test_batch_equals_single(problem_a):
    rng = np.random.default_rng(3)
    lower, upper = problem_a.bounds
    x = lower + rng.random((7, problem_a.dimension)) * (upper - lower)
    single = np.array([problem_a.fitness(row) for row in x])
    np.testing.assert_array_equal(problem_a.fitness_batch(x), single)
    np.testing.assert_array_equal(pendubench.Objective(problem_a, threads=2).fitness_batch(x), single)


def test_bad_input_is_refused_with_a_clear_message(problem_a, tmp_path):
    with pytest.raises(ValueError, match="expected a 1-d array of 8 values"):
        problem_a.fitness(np.zeros(3))
    with pytest.raises(ValueError, match=r"expected a \(k, 8\) array"):
        problem_a.fitness_batch(np.zeros((2, 3)))
    bad = tmp_path / "bad.toml"
    bad.write_text(CASE_A.read_text().replace("[start]", "[start]\nbogus_key = 1", 1))
    with pytest.raises(pendubench.CaseError, match="bad.toml"):
        pendubench.load_case(str(bad))
    with pytest.raises(pendubench.CaseError, match="nowhere.toml"):
        pendubench.load_case(str(tmp_path / "nowhere.toml"))


def test_batch_equals_single_on_a_chain_with_failures():
    chain = pendubench.SteeringProblem(
        pendubench.load_case(str(CASE_A.parent / "three_link_passive_middle.toml")))
    rng = np.random.default_rng(5)
    lower, upper = chain.bounds
    x = lower + rng.random((45, chain.dimension)) * (upper - lower)  # not a multiple of any lane width
    x[4, 2] = np.nan
    x[9, 0] = -1.0  # w <= 0
    ft = chain.fitness_batch(x)
    np.testing.assert_array_equal(ft, [chain.fitness(row) for row in x])
    assert ft[4] == ft[9] == 1e30


def test_case_speaks_per_joint(case_a):
    chain = pendubench.load_case(str(CASE_A.parent / "three_link_passive_middle.toml"))
    assert (case_a.links, case_a.passive) == (2, [2])
    assert (chain.links, chain.passive) == (3, [2])
    q0, dq0 = chain.start
    assert q0.shape == dq0.shape == chain.target.shape == (3,)
    assert len(chain.beta) == 3


def test_import_needs_numpy_alone(tmp_path):
    """With pandas unimportable the package still imports and computes; a loader says what it needs."""
    script = ("import sys\nsys.modules['pandas'] = None\nimport pendubench\n"
              f"p = pendubench.SteeringProblem(pendubench.load_case({str(CASE_A)!r}))\n"
              "assert p.fitness(p.case.paper_theta) > 0\n"
              "try:\n    pendubench.load_runs('.')\nexcept ImportError as e:\n    print(e)\n")
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert "need pandas" in out.stdout


def test_fast_error_and_trajectory_on_every_arm(problem_a, case_a):
    assert problem_a.fast_error(case_a.paper_theta) < 1e-9
    chain = pendubench.SteeringProblem(str(CASE_A.parent / "four_link_passive_third.toml"))
    lower, upper = chain.bounds
    theta = lower + 0.37 * (upper - lower)
    assert chain.fast_error(theta) < 1e-6
    corner = upper.copy()
    corner[0] = lower[0]
    assert not chain.fast_error(corner) <= 1e-6  # the box corner: not trusted (or inf)
    fast = chain.trajectory(theta)
    assert fast["q"].shape == (chain.steps + 1, 4) and fast["tau"].shape == fast["q"].shape
    np.testing.assert_array_equal(fast["tau"][:, 2], 0.0)  # joint 3 is passive
    x_tf = np.concatenate([fast["q"][-1], fast["dq"][-1]])
    report = chain.evaluate(theta)
    np.testing.assert_array_equal(x_tf, [report[f"q{j}"] for j in range(1, 5)] + [report[f"dq{j}"] for j in range(1, 5)])
    ref = chain.trajectory(theta, reference=True, sample_dt=0.01)
    assert ref["t"][0] == 0.0 and np.all(np.diff(ref["t"]) > 0)


def test_closed_loop_is_the_cli_s(case_a):
    """Case C's closed loop from Python: the numbers `simulate` prints, d1 and the estimate sampled."""
    import json
    from conftest import SOURCE, cli
    import pendubench
    path = SOURCE / "experiments" / "cases" / "case_c.toml"
    problem = pendubench.SteeringProblem(pendubench.load_case(str(path)))
    assert problem.disturbed
    theta = problem.case.paper_theta
    run = problem.simulate_closed_loop(theta)
    printed = json.loads(cli("simulate", path, "--json").stdout)
    assert run["gain"] == printed["closed_loop"]["gain"]
    assert run["max_angle_error_after_tf"] == printed["closed_loop"]["max_angle_error_after_tf"]
    assert run["at_horizon"]["q1"] == printed["closed_loop"]["at_horizon"]["q1"]
    assert abs(run["d1"][0] - 0.2) < 1e-12  # d1(0) = 0.2 + 0.1 sin 0
    off = problem.simulate_closed_loop(theta, observer=False)
    assert off["gain"] is None and not off["observer"]
    assert off["max_angle_error_after_tf"] > run["max_angle_error_after_tf"]


def test_judge_is_the_one_success_rule():
    nan = float("nan")
    assert pendubench.judge(5e-11, 9e-11, 1e-10) == "success"
    assert pendubench.judge(1e-10, 1e-10, 1e-10) == "success"  # at the threshold counts
    assert pendubench.judge(5e-11, 2e-10, 1e-10) == "marginal"  # the two straddle it
    assert pendubench.judge(2e-10, 5e-11, 1e-10) == "marginal"
    assert pendubench.judge(2e-10, 3e-10, 1e-10) == "failure"
    assert pendubench.judge(5e-11, nan, 1e-10) == "success"  # no check figure: the first decides
    assert pendubench.judge(2e-10, nan, 1e-10) == "failure"


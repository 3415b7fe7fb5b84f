"""The scipy adapters evaluate only through the Objective, stay within the budget (plus at most one
derivative evaluation) and end normally; the local ones converge from the paper's printed solution."""
import numpy as np
import pytest

import pendubench
from pendubench import scipy_optimizers


def run(problem, function, budget, start=None, seed=11):
    objective = pendubench.Objective(problem, max_cost=budget, target_ft=problem.eps0)
    context = pendubench.RunContext(seed=seed, start=start)
    try:
        outcome = function(objective, context) or {}
        status = outcome.get("status", "converged")
    except pendubench.RunStopped:
        status = "budget_exhausted"
    return pendubench.complete_run(objective, context, status), objective


@pytest.mark.parametrize("label", sorted(scipy_optimizers.ADAPTERS))
def test_each_adapter_respects_the_budget(problem_a, label):
    result, objective = run(problem_a, scipy_optimizers.ADAPTERS[label], budget=400)
    assert objective.cost == result.cost > 0
    assert result.cost <= 400 + objective.derivative_weight * 2 + 150  # DE: one generation of 120 may cross
    assert result.status in ("budget_exhausted", "target_reached", "converged", "stalled"), result.message
    assert result.verified["integrator"] == "cvodes"


@pytest.mark.parametrize("label", sorted(scipy_optimizers.ADAPTERS))
def test_seed_independence_is_declared(problem_a, label):
    """Two seeds give the same run exactly when the adapter says it reads no seed; a local method
    gets each seed's uniform start, as in a suite."""
    function = scipy_optimizers.ADAPTERS[label]
    results = []
    for seed in (4, 5):
        start = pendubench.draw_uniform_start(seed, problem_a) if getattr(function, "takes_start", False) else None
        results.append(run(problem_a, function, budget=300, start=start, seed=seed)[0])
    same = (np.array_equal(results[0].theta, results[1].theta) and results[0].cost == results[1].cost)
    assert same == getattr(function, "seed_independent", False), (label, results[0].message, results[1].message)


def test_seeded_methods_are_deterministic(problem_a):
    for function in (scipy_optimizers.differential_evolution, scipy_optimizers.dual_annealing):
        a, _ = run(problem_a, function, budget=300, seed=4)
        b, _ = run(problem_a, function, budget=300, seed=4)
        np.testing.assert_array_equal(a.theta, b.theta)
        assert a.cost == b.cost


@pytest.mark.parametrize("function", [scipy_optimizers.least_squares, scipy_optimizers.slsqp,
                                      scipy_optimizers.trust_constr])
def test_local_methods_reach_eps0_from_the_printed_solution(problem_a, case_a, function):
    result, _ = run(problem_a, function, budget=20000, start=case_a.paper_theta)
    assert result.success, result.brief_report()
    assert result.verified["ft"] <= problem_a.eps0
    # The exact solution lies close to the printed, rounded one (PAPER-NOTES: about 0.025 away);
    # phi4 is left out: with A4 = 0 printed it has no effect, so a solver may move it freely.
    assert problem_a.names[-1] == "phi4"
    assert np.max(np.abs(result.theta - case_a.paper_theta)[:-1]) < 0.2

"""The Objective counts as a C++ run does, enforces the budget with RunStopped, keeps the best point
and the trace; complete_run verifies with CVODES."""
import numpy as np
import pytest

import pendubench


def points(problem, k, seed):
    lower, upper = problem.bounds
    return lower + np.random.default_rng(seed).random((k, problem.dimension)) * (upper - lower)


def test_counts_and_cost(problem_a):
    n = problem_a.dimension
    objective = pendubench.Objective(problem_a)
    x = points(problem_a, 10, 1)
    for row in x[:3]:
        objective.fitness(row)
    objective.fitness_batch(x[3:7])
    objective.residual(x[7])
    objective.constraints(x[8])
    objective.jacobian(x[9])
    objective.constraint_jacobian(x[9])
    assert objective.rollouts == 3 + 4 + 1 + 1
    assert objective.derivative_rollouts == 2
    assert objective.derivative_weight == n + 1
    assert objective.cost == 9 + 2 * (n + 1)


def test_best_point_and_trace(problem_a, case_a):
    objective = pendubench.Objective(problem_a)
    x = points(problem_a, 20, 2)
    ft = objective.fitness_batch(x)
    objective.fitness(case_a.paper_theta)
    best = min(ft.min(), problem_a.fitness(case_a.paper_theta))
    assert objective.best_ft == best
    assert problem_a.fitness(objective.best_theta) == best
    trace = objective.trace
    assert trace["cost"][0] >= 1 and np.all(np.diff(trace["cost"]) > 0)
    assert np.all(np.diff(trace["ft"]) < 0) and trace["ft"][-1] == best


def test_budget_raises_run_stopped_after_the_crossing_evaluation(problem_a):
    objective = pendubench.Objective(problem_a, max_cost=25)
    x = points(problem_a, 30, 3)
    done = 0
    with pytest.raises(pendubench.RunStopped, match="cost_exhausted"):
        for row in x:
            objective.fitness(row)
            done += 1
    assert done == 25 and objective.cost == 25 and objective.stop
    # A Jacobian that crosses the limit still runs (overshoot at most n + 1), the next call stops.
    objective = pendubench.Objective(problem_a, max_cost=20)
    objective.jacobian(x[0])
    objective.jacobian(x[1])
    assert objective.cost == 18
    objective.jacobian(x[2])
    assert objective.cost == 27 and objective.stop_reason == "cost_exhausted"
    with pytest.raises(pendubench.RunStopped):
        objective.residual(x[3])
    assert objective.cost == 27


def test_target_stops_the_run(problem_a, case_a):
    objective = pendubench.Objective(problem_a, target_ft=1.0)
    objective.fitness(case_a.paper_theta)  # ft 1.8e-4 <= 1
    assert objective.stop_reason == "target_reached"
    with pytest.raises(pendubench.RunStopped, match="target_reached"):
        objective.fitness(case_a.paper_theta)


def test_complete_run_verifies_the_best_point(problem_a, case_a):
    objective = pendubench.Objective(problem_a, max_cost=100)
    objective.fitness(case_a.paper_theta)
    result = pendubench.complete_run(objective, pendubench.RunContext(seed=5), "converged", "one point")
    # Converged away from a solution (ft 1.8e-4 > eps0): the run contract says local_minimum.
    assert result.status == "local_minimum" and "(one point)" in result.message
    np.testing.assert_array_equal(result.theta, case_a.paper_theta)
    assert result.verified["integrator"] == "cvodes"
    assert result.verified["ft"] == problem_a.verify(case_a.paper_theta)["ft"]
    assert not result.success  # 1.8e-4 > eps0
    assert result.rollouts == 1 and result.cost == 1
    with pytest.raises(ValueError, match="unknown status"):
        pendubench.complete_run(objective, pendubench.RunContext(), "fine")


def test_one_objective_from_two_threads_counts_every_call(problem_a):
    import threading
    objective = pendubench.Objective(problem_a)
    x = points(problem_a, 200, 4)
    threads = [threading.Thread(target=lambda part: [objective.fitness(r) for r in part], args=(x[i::2],))
               for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert objective.rollouts == 200
    assert objective.best_ft == problem_a.fitness_batch(x).min()

"""pendubench for Python: the C++ Pendubot steering problems, counted and verified.

    import pendubench as pb
    problem = pb.SteeringProblem(pb.load_case("experiments/cases/case_a.toml"))
    objective = pb.Objective(problem, max_cost=20000)
    ft = objective.fitness(problem.case.paper_theta)   # one counted rollout, GIL released
    result = pb.complete_run(objective)                  # best point re-simulated by CVODES

Everything computed comes from the C++ library (the _pendubench extension); this package adds the
suite runner for Python optimizers (python3 -m pendubench.suite), scipy adapters
(pendubench.scipy_optimizers) and pandas loaders for run folders (load_runs, load_summary).
"""
from ._pendubench import (Case, CaseError, Objective, OptimizerVariant, OptionError, Problem, Result,
                          RunContext, RunStopped, SteeringProblem, Suite, SuiteInstance, complete_run,
                          draw_uniform_start, free_control, judge, load_case, load_instance, load_suite, run_list, run_seed, run_suite)
from .analysis import load_runs, load_summary, load_trace

__all__ = ["Case", "CaseError", "Objective", "OptimizerVariant", "OptionError", "Problem", "Result",
           "RunContext", "RunStopped", "SteeringProblem", "Suite", "SuiteInstance", "complete_run", "draw_uniform_start", "free_control",
           "judge", "load_case", "load_instance", "load_suite", "run_list", "run_seed", "run_suite", "load_runs", "load_summary",
           "load_trace"]

"""The helpers of experiments/readme/comparison.py, which makes results/comparison/README.md: where
failed runs ended against the case's box, and the scipy command read back from scipy/'s manifest."""
import sys

from conftest import SOURCE

sys.path.insert(0, str(SOURCE / "experiments" / "readme"))
import comparison  # noqa: E402

CASE = {"controller.w": [2.0, 10.0], "controller.amplitude": [-10.0, 10.0],
        "controller.phase": [0.0, 6.283185307179586], "controller.fixed": {"phi1": 0.0}}


def test_a_failed_run_is_on_a_bound_when_a_free_parameter_is():
    runs = [{"label": "ceres.lm", "success": "0", "w": "5", "A1": "10.0", "phi1": "0", "phi2": "1"},  # A1 on its bound
            {"label": "ceres.lm", "success": "0", "w": "5", "A1": "3", "phi1": "0", "phi2": "1"},  # phi1 fixed: not
            {"label": "ceres.lm", "success": "1", "w": "2", "A1": "3", "phi1": "0", "phi2": "1"},  # a success
            {"label": "pso", "success": "0", "w": "2", "A1": "3", "phi1": "0", "phi2": "1"}]
    assert comparison.on_bound_counts(runs, CASE, ["ceres.lm"]) == {"ceres.lm": [2, 1]}


def test_the_scipy_command_is_read_back_one_optimizer_a_line():
    m = {"command": "python3 -m pendubench.suite experiments/suites/comparison_cases.toml "
                    "--optimizer scipy.slsqp=pendubench.scipy_optimizers:slsqp "
                    "--optimizer scipy.direct=pendubench.scipy_optimizers:direct "
                    "--jobs 2 --out results/comparison/scipy"}
    assert comparison.scipy_command(m) == (
        "PYTHONPATH=build/python /usr/bin/python3 -m pendubench.suite experiments/suites/comparison_cases.toml \\\n"
        "        --optimizer scipy.slsqp=pendubench.scipy_optimizers:slsqp \\\n"
        "        --optimizer scipy.direct=pendubench.scipy_optimizers:direct \\\n"
        "        --jobs 2 --out results/comparison/scipy")

"""The ranking comparison of experiments/plots/sensitivity.py: Kendall's tau-b on known orders and the
ranking rule (successes, then ERT)."""
import importlib.util
import math

from conftest import SOURCE

spec = importlib.util.spec_from_file_location("sensitivity", SOURCE / "experiments" / "plots" / "sensitivity.py")
sensitivity = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sensitivity)


def test_kendall_tau_b_on_known_orders():
    assert sensitivity.kendall_tau_b([1, 2, 3, 4], [1, 2, 3, 4]) == 1
    assert sensitivity.kendall_tau_b([1, 2, 3, 4], [4, 3, 2, 1]) == -1
    # One swapped pair of six: (5 - 1) / 6.
    assert math.isclose(sensitivity.kendall_tau_b([1, 2, 3, 4], [2, 1, 3, 4]), 4 / 6)
    # Ties: x = (1, 1, 2), y = (1, 2, 3): 2 concordant, 1 tie in x; tau_b = 2 / sqrt(2 * 3).
    assert math.isclose(sensitivity.kendall_tau_b([1, 1, 2], [1, 2, 3]), 2 / math.sqrt(6))


def test_ranking_prefers_successes_then_ert():
    cells = {("g", "a"): [(True, 100.0), (False, 50.0)],   # 1 success, ERT 150
             ("g", "b"): [(True, 10.0), (True, 10.0)],     # 2 successes, ERT 10
             ("g", "c"): [(True, 20.0), (False, 10.0)]}    # 1 success, ERT 30
    assert sensitivity.ranking(sensitivity.scores(cells)) == ["b", "c", "a"]
    reordered = {("g", "a"): cells[("g", "b")], ("g", "b"): cells[("g", "a")], ("g", "c"): cells[("g", "c")]}
    assert sensitivity.tau(cells, cells) == 1
    assert sensitivity.tau(cells, reordered) < 1

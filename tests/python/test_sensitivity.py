"""The data of experiments/plots/sensitivity.py: Kendall's tau-b on known orders, the ranking rule
(successes, then ERT) and where failed runs ended (bound_endings.csv). The README made from these files
is tested with its figures module (test_readme_sensitivity.py)."""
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


def test_bound_endings_counts_any_phase_and_amplitude_bound(tmp_path):
    rows = ["label,success,ended_at",
            "ceres.lm,0,bound:phi2+A3",     # on a bound: a phase and an amplitude
            "ceres.lm,0,bound:w",           # on a bound, neither a phase nor an amplitude
            "ceres.dogleg,0,low_energy_basin",
            "nlopt.ld_lbfgs,1,bound:phi3",  # a success: not counted
            "pso,0,bound:A1"]               # not one of BOUND_METHODS
    (tmp_path / "runs.csv").write_text("\n".join(rows) + "\n")
    assert sensitivity.bound_endings(tmp_path) == (3, 2, 1, 1)

"""pendubench.free_control is the strategy `pendubench optimal` runs: the same report, number for
number, and a verified verdict that follows the one success rule."""
import json

import pytest

import pendubench
from conftest import CASE_A, cli


def test_same_report_as_the_cli(case_a):
    report = pendubench.free_control(case_a, "effort", tf=1.3749, knots=30, max_knots=30)
    printed = json.loads(cli("optimal", CASE_A, "--objective", "effort", "--tf", "1.3749", "--knots", "30",
                             "--max-knots", "30", "--json").stdout)
    for key in ("objective_value", "effort", "peak_torque_nm", "tf_s", "intervals", "success", "marginal"):
        assert report[key] == printed[key], key
    assert report["verified"]["ft"] == printed["verified"]["ft"]
    assert report["verified"]["ft_check"] == printed["verified"]["ft_check"]
    # The verdict: success exactly when both reference figures are at or below eps0.
    both = max(report["verified"]["ft"], report["verified"]["ft_check"]) <= report["eps0"]
    assert report["success"] == (both and report["ipopt"]["converged"])
    lines = report["controls_csv"].splitlines()
    assert lines[1] == "t_s,tau1_nm,node"
    assert len(lines) == 2 + 2 * 30 + 1  # comment, header, knots and midpoints


def test_bad_requests_are_refused_by_field(case_a):
    with pytest.raises(ValueError, match="umax"):
        pendubench.free_control(case_a, "time", tf=1.0)
    with pytest.raises(ValueError, match="tf"):
        pendubench.free_control(case_a, "effort")
    with pytest.raises(ValueError, match="fourier_theta"):
        pendubench.free_control(case_a, "effort", tf=1.0, start_theta=[1.0, 2.0])

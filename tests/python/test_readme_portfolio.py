"""The table of results/portfolio/README.md (experiments/readme/portfolio.py): per case, successes,
marginal runs, median and 90th-percentile (nearest-rank) wall time and median cost from runs.csv."""
import sys

from conftest import SOURCE

sys.path.insert(0, str(SOURCE / "experiments" / "readme"))
import portfolio  # noqa: E402


def run(case, k, success="1", cost=100, status="target_reached"):
    return {"run": str(k), "case": case, "instance": "0", "success": success, "marginal": "0",
            "wall_s": str(k / 1000), "cost": str(cost), "status": status, "verified_ft": "1e-3"}


def test_the_90th_percentile_is_the_nearest_rank():
    assert portfolio.p90(range(1, 11)) == 9
    assert portfolio.p90(list(range(100, 0, -1))) == 90
    assert portfolio.p90([5]) == 5


def test_the_table_has_a_row_per_case_with_its_times_and_cost():
    rows = [run("case_a", k, cost=c) for k, c in zip(range(1, 11), [10, 20, 30, 40, 50, 60, 70, 80, 90, 100])]
    rows += [run("case_b", 5), run("case_b", 7, success="0", status="budget_exhausted")]
    text = portfolio.run_table({"cases": rows})
    assert "| Case A | 10/10 | 0 | 6 ms | 9 ms | 55 |" in text
    assert "| Case B | 1/2 | 0 | 6 ms | 5 ms | 100 |" in text
    assert portfolio.failures({"cases": rows}) == \
        "The run that fails ends when its budget runs out: case_b#0 (run 7) at verified ft 1.0e-03."


def test_the_regenerate_command_is_the_manifests_without_the_whole_shard():
    m = {"command": "pendubench run experiments/suites/portfolio.toml --jobs 1 --shard 1/1 "
                    "--out results/portfolio/cases"}
    assert portfolio.command(m) == \
        "build/pendubench run experiments/suites/portfolio.toml --jobs 1 --out results/portfolio/cases"

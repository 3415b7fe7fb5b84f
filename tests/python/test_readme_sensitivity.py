"""The helpers of experiments/readme/sensitivity.py, which makes results/sensitivity/README.md (and
gives results/comparison's figures module the sensitivity figures it quotes): how a change is read
from the suite and case files and how settings and ranks are written."""
import sys
from pathlib import Path

from conftest import SOURCE

sys.path.insert(0, str(SOURCE / "experiments" / "readme"))
import sensitivity  # noqa: E402 (experiments/readme/sensitivity.py, not experiments/plots/)


def test_numbers_are_written_as_the_readmes_write_them():
    assert [sensitivity.number(x) for x in (1.0, 0.001, 1e-08, 6.283185307179586, "periodic")] == \
        ["1", "0.001", "1e-8", "2 pi", '"periodic"']
    assert sensitivity.value([0.0, 6.283185307179586]) == "[0, 2 pi]"
    assert sensitivity.count(80000) == "80 000"


def test_ranks_compress_to_ranges():
    assert sensitivity.compress([8, 2, 3, 4, 5, 6]) == "2-6, 8"
    assert sensitivity.compress([13, 3, 4, 5, 8, 11]) == "3-5, 8, 11, 13"


def setting(budget=20000, eps0=1e-10, override=False, w=(2.0, 10.0), case="c.toml"):
    s = {"budget": budget, "eps0": eps0, "eps0_override": override, "suite": {"optimizers": [{"name": "pso"}]},
         "cases": {g: (Path(f"/x/{g}_{case}"), {"controller.w": list(w), "fitness.eps0": 1e-10})
                   for g in ("case_a", "case_b")}}
    return s


def test_differences_name_each_changed_setting_once():
    base = setting()
    assert sensitivity.differences(base, setting()) == []
    assert sensitivity.differences(base, setting(budget=5000)) == [("budget", 5000, 20000)]
    assert sensitivity.differences(base, setting(eps0=1e-8, override=True)) == [("eps0", 1e-8, 1e-10)]
    w1 = setting(w=(1.0, 10.0), case="w1.toml")
    diffs = sensitivity.differences(base, w1)
    assert diffs == [("controller.w", [1.0, 10.0], [2.0, 10.0])]  # shared by both cases: once
    assert sensitivity.short_change(diffs) == "w = [1, 10]"
    text = sensitivity.what_differs(base, w1, diffs)
    assert text.startswith("`controller.w = [1, 10]` instead of [2, 10] (") and "case_a_w1.toml" in text
    assert sensitivity.what_differs(base, setting(budget=5000), [("budget", 5000, 20000)]) == \
        "5 000 rollouts per run instead of 20 000"


def test_the_committed_folder_reads_its_changes_from_the_suites():
    st = sensitivity.Study(SOURCE / "results" / "sensitivity")
    for name in st.names:
        assert st.diffs[name], f"{name}: the suite differs from the base in nothing"
    assert st.largest_budget() == max(st.names, key=lambda n: st.var[n]["budget"])

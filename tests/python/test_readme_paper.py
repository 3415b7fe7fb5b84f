"""results/paper/README.md is made from the paper job's files by experiments/readme/paper.py: a tiny
job's folder has every file it needs, and the assumptions its template lists are the case files'."""
import sys
import tomllib

from conftest import SOURCE, cli

sys.path.insert(0, str(SOURCE / "experiments" / "readme"))
import paper  # noqa: E402
import readme  # noqa: E402

TEMPLATE = (SOURCE / "experiments" / "readme" / "paper.md").read_text()
CASES = SOURCE / "experiments" / "cases"


def test_the_assumptions_are_the_case_files_notes():
    text = readme.make("results/paper")
    for name in ("case_a", "case_b", "case_c"):
        case = tomllib.loads((CASES / f"{name}.toml").read_text())
        block = (f"{case['title']}. Assumptions (from `experiments/cases/{name}.toml`):\n\n"
                 + "".join(f"- {note}\n" for note in case["notes"]))
        assert block in text, f"results/paper/README.md: the assumptions of {name} are not its case file's notes"


def test_a_tiny_jobs_folder_makes_the_readme(tmp_path):
    suite = tmp_path / "paper.toml"
    suite.write_text(f'name = "paper"\nseeds = "numbered"\nrepetitions = 2\n[budget]\nmax_cost = 400\n'
                     f'[[cases]]\nfile = "{CASES / "case_a.toml"}"\n[[cases]]\nfile = "{CASES / "case_b.toml"}"\n'
                     '[[optimizers]]\nlabel = "paper"\nname = "pso"\n')
    out = tmp_path / "out"
    cli("paper", "--suite", suite, "--cases", CASES, "--out", out, "--threads", "2", "--sample-dt", "0.05")
    assert not (out / "README.md").exists()
    text = readme.render(TEMPLATE, paper.figures(out), "experiments/readme/paper.md")
    assert f"    build/pendubench paper --suite {suite} " in text
    assert "2 runs (seeds 1..2) per case" in text and "400 rollouts each" in text
    assert "trajectories/*.csv` (CVODES, every 0.05 s)" in text and "Gain sweep (horizon 3 s)" in text
    assert "This job took " in text and " s (job.csv), its suite's runs " in text
    assert "| printed (eq. 24) | diverges without the observer" in text
    # A folder without job.csv states its suite's time only.
    (out / "job.csv").unlink()
    text = readme.render(TEMPLATE, paper.figures(out), "experiments/readme/paper.md")
    assert "The suite's runs took " in text and "job.csv" not in text

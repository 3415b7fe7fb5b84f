"""Every results/*/README.md is its render by experiments/readme/readme.py from its folder's files:
a folder whose files moved without its README being remade fails here, and the tool's own rules
(a key used and not given, given and not used, a missing input) are errors that name the file."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "experiments" / "readme"))
import readme  # noqa: E402


@pytest.mark.parametrize("folder", list(readme.FOLDERS))
def test_committed_readme_is_its_render(folder):
    committed = (ROOT / folder / "README.md").read_text()
    assert committed == readme.make(folder), (
        f"{folder}/README.md differs from its render: run /usr/bin/python3 experiments/readme/readme.py {folder}")


def test_every_results_readme_has_a_template():
    found = {str(p.parent.relative_to(ROOT)) for p in (ROOT / "results").rglob("README.md")}
    assert found == set(readme.FOLDERS)


def test_a_key_the_figures_do_not_give_is_an_error():
    with pytest.raises(readme.ReadmeError, match="uses b"):
        readme.render("{{a}} and {{b}}", {"a": 1}, "t.md")


def test_a_figure_the_template_never_uses_is_an_error():
    with pytest.raises(readme.ReadmeError, match="gives b"):
        readme.render("{{a}}", {"a": 1, "b": 2}, "t.md")


def test_render_replaces_every_key():
    assert readme.render("x={{ a }}, y={{b}}\n", {"a": 1.5, "b": "t"}, "t.md") == "x=1.5, y=t\n"


def test_unknown_folder_exits_2():
    p = subprocess.run([sys.executable, str(ROOT / "experiments" / "readme" / "readme.py"), "results/nope"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "results/nope" in p.stderr and "allowed" in p.stderr

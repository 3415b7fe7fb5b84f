"""experiments/plots/animate.py draws any arm from a solution file: a GIF with one frame per sample."""
import subprocess
import sys

import pytest

from conftest import SOURCE

PIL = pytest.importorskip("PIL.Image")


@pytest.mark.parametrize("case,solution", [
    ("case_a", "printed"),
    ("three_link_passive_middle", str(SOURCE / "results/nlink/solutions/three_link_passive_middle.toml")),
])
def test_writes_a_gif_with_a_frame_per_sample(tmp_path, case, solution):
    out = tmp_path / f"{case}.gif"
    subprocess.run([sys.executable, str(SOURCE / "experiments/plots/animate.py"),
                    str(SOURCE / f"experiments/cases/{case}.toml"), solution, str(out), "--fps", "5"],
                   check=True, capture_output=True)
    with PIL.open(out) as gif:
        assert gif.n_frames >= 5  # tf is at least 2 pi / 10 s, 5 frames a second
        assert gif.size[0] > 100

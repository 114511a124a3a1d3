"""The README's Python API example runs as printed, and its ten grains settle on the base."""
import contextlib
import io
import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def test_the_readme_api_example_runs_and_its_grains_rest_on_the_base():
    text = README.read_text()
    section = text[text.index("## The Python API"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    namespace = {}
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        exec(compile(code, str(README), "exec"), namespace)
    sim, stats = namespace["sim"], namespace["stats"]
    assert printed.getvalue()
    assert stats.n_unconverged == 0
    # 0.1 s after being placed 1 mm above the base, every grain lies on it (centre below one
    # diameter) and has all but stopped (speed below 1 % of sqrt(g d))
    assert np.all(np.isfinite(sim.positions)) and np.all(sim.positions[:, 1] < 1.5e-3)
    assert np.max(np.linalg.norm(sim.velocities, axis=1)) < 0.01 * np.sqrt(9.81 * 1e-3)

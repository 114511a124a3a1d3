"""``figures/continuum.py`` runs on the committed data and its VTK file holds the committed predictions.

The script is run in its own process for each preset with a ``continuum.json``; its PNG and PDF
are written afresh and ``figures/out/vtk/continuum.vtu`` read back with meshio, its points and
fields compared with the JSON file, read independently of the script.
"""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "figures" / "out"
PRESETS = ("paper", "letter-vertex-gaps")
FIELDS = {"no-slip": "no_slip", "coulomb": "coulomb", "slip-law": "slip_law",
          "slip-law, package reading": "slip_law_package"}


@pytest.mark.parametrize("preset", PRESETS)
def test_continuum_figure_draws_the_committed_predictions(preset):
    outputs = [OUT / "continuum.png", OUT / "continuum.pdf", OUT / "vtk" / "continuum.vtu"]
    for path in outputs:
        path.unlink(missing_ok=True)
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "continuum.py")], cwd=ROOT, capture_output=True,
                            text=True, timeout=300, env={**os.environ, "GRANULAR_SLIP_PRESET": preset})
    assert result.returncode == 0, result.stderr
    assert all(path.stat().st_size > 0 for path in outputs)
    table = json.loads((ROOT / "data" / "processed" / preset / "continuum.json").read_text())
    held = table["held_out"]["predictions"] if table["held_out"] else []
    entries = ([(p, 0) for p in table["in_sample"]["predictions"] if p["flowing"]]
               + [(p, 1) for p in held if p["flowing"]])
    mesh = meshio.read(OUT / "vtk" / "continuum.vtu")
    assert len(mesh.points) == len(entries) > 0
    ratio = [math.tan(math.radians(p["angle_deg"])) / p["mu_pw"] for p, _ in entries]
    np.testing.assert_allclose(mesh.points[:, 0], ratio, rtol=1e-12)
    np.testing.assert_allclose(mesh.points[:, 1], [p["predicted"]["no-slip"] / p["measured"] for p, _ in entries],
                               rtol=1e-12)
    np.testing.assert_array_equal(mesh.points[:, 2], 0.0)
    np.testing.assert_array_equal(mesh.point_data["held_out"], [k for _, k in entries])
    np.testing.assert_array_equal(mesh.point_data["measured"], [p["measured"] for p, _ in entries])
    for case, field in FIELDS.items():
        expected = [math.nan if p["predicted"][case] is None else p["predicted"][case] for p, _ in entries]
        np.testing.assert_array_equal(mesh.point_data[field], expected)

"""The commands of granular-slip on one small chute run: run, summary, vtk, profiles."""
import contextlib
import io
import json

import numpy as np
import pytest
from _chute_configs import write_config

from granular_slip.cli import main
from granular_slip.io.runfile import load_run

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Keys that `summary --json` must give for a complete run.
JSON_KEYS = {"v_slip", "gamma_dot_wall", "mu_w", "mu_pw", "steady", "flowing", "slip_number",
             "inertial_number_wall", "bed_height", "n_bodies", "wall_seconds", "unconverged_steps", "status",
             "velocity_drift", "energy_drift", "momentum_balance_error", "steps", "iterations_mean"}


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """(run file, stdout of ``granular-slip run``) of the small chute, run once for the module."""
    directory = tmp_path_factory.mktemp("cli")
    config = write_config(directory)
    output = directory / "run.h5"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["run", str(config), "-o", str(output), "--no-progress"])
    assert code == 0
    return output, stdout.getvalue()


def test_run_writes_a_complete_run_file_and_prints_the_summary(ran):
    path, stdout = ran
    run = load_run(path)
    assert run.provenance["status"] == "complete"
    assert run.wall is not None and run.profiles is not None
    assert not (path.parent / "run.h5.checkpoint").exists()
    for label in ("slip velocity v_slip", "wall shear rate", "mu_w / mu_pw", "slip number", "steady",
                  "velocity drift", "bed height H / d", "unconverged steps", "cost"):
        assert label in stdout
    assert f"bodies N {run.frames[0].n_bodies}" in " ".join(stdout.split())


def test_summary_json_is_one_object_with_the_wall_values(ran, capsys):
    path, _ = ran
    assert main(["summary", str(path), "--json"]) == 0
    out = capsys.readouterr().out
    summary = json.loads(out)  # the whole output is one JSON document
    assert isinstance(summary, dict)
    assert JSON_KEYS <= set(summary)
    run = load_run(path)
    assert summary["status"] == "complete"
    assert summary["n_bodies"] == run.frames[0].n_bodies
    assert summary["mu_pw"] == 0.8
    assert summary["v_slip"] == run.wall["v_slip"]
    assert summary["steady"] is bool(run.wall["steady"])
    assert summary["units"]["v_slip"] == "m/s"
    # the bed is built for H = 6 d_p from a nominal solid fraction and measured after deposition:
    # within 20 % of the request (the deposit's solid fraction is not the nominal 0.80 exactly)
    assert summary["bed_height_over_d"] == pytest.approx(6.0, rel=0.2)


def test_summary_prints_the_table(ran, capsys):
    path, stdout = ran
    assert main(["summary", str(path)]) == 0
    table = capsys.readouterr().out
    assert table.splitlines() == stdout.splitlines()[: len(table.splitlines())]


def test_vtk_export_is_read_back_by_pyvista(ran, tmp_path):
    pyvista = pytest.importorskip("pyvista")
    path, _ = ran
    run = load_run(path)
    directory = tmp_path / "vtk"
    assert main(["vtk", str(path), "-o", str(directory)]) == 0
    assert len(list(directory.glob("frame_*.vtu"))) == len(run.frames)
    reader = pyvista.get_reader(str(directory / "run.pvd"))
    assert np.allclose(reader.time_values, [frame.time for frame in run.frames], rtol=1e-15, atol=0)
    reader.set_active_time_value(reader.time_values[-1])
    bodies, base, contacts = reader.read()
    assert bodies.n_cells == run.frames[-1].n_bodies
    assert contacts.n_cells == run.frames[-1].n_contacts
    assert np.array_equal(np.asarray(bodies.cell_data["omega"]), run.frames[-1].omegas)
    assert not (directory / "last.png").exists()


def test_vtk_png_writes_the_last_frame(ran, tmp_path):
    pytest.importorskip("pyvista")
    path, _ = ran
    assert main(["vtk", str(path), "-o", str(tmp_path), "--png"]) == 0
    assert (tmp_path / "last.png").read_bytes().startswith(PNG_SIGNATURE)


def test_profiles_writes_a_png(ran, tmp_path):
    from matplotlib.image import imread

    path, _ = ran
    figure = tmp_path / "profiles.png"
    assert main(["profiles", str(path), "-o", str(figure)]) == 0
    assert figure.read_bytes().startswith(PNG_SIGNATURE)
    image = imread(figure)
    assert image.shape[1] > image.shape[0] > 100  # five panels side by side
    assert np.ptp(image[..., :3]) > 0.5  # not a blank canvas
    assert [p.name for p in tmp_path.iterdir()] == ["profiles.png"]  # no temporary file left

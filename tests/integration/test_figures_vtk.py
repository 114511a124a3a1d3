"""The figures' VTK files hold the committed data they are made from.

Each writer of ``figures/vtk_out.py`` is run on the committed data (h_stop
brackets and trials, the campaign presets' grain shapes, the preset's profiles and
runs.csv, the base-case snapshot) into a temporary directory; each file is read
back with meshio and its points, cells and fields compared with the source,
read independently of the writer.
"""
import csv
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "figures"))
import fig1_hstop  # noqa: E402
import paths  # noqa: E402
import vtk_out  # noqa: E402

sys.path.pop(0)

from granular_slip.analysis.fit import partition_runs, wall_ratio  # noqa: E402
from granular_slip.analysis.hstop import read_hstop  # noqa: E402
from granular_slip.campaign import read_rows  # noqa: E402
from granular_slip.geometry import elliptic_polygon  # noqa: E402
from granular_slip.io.snapshot import read_snapshot  # noqa: E402

HSTOP_DIRECTORIES = (paths.HSTOP, paths.HSTOP_FROM_FLOW)
#: The largest snapshot the repository holds [bytes].
SNAPSHOT_BYTES = 3 * 2**20


def cell_values(mesh, name):
    """One cell array over every block."""
    return np.concatenate(mesh.cell_data[name])


def csv_rows(path):
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def same(got, expected):
    np.testing.assert_array_equal(np.asarray(got, dtype=float), np.asarray(expected, dtype=float))


def test_shapes_are_the_campaign_grains_at_their_diameters(tmp_path):
    shapes = fig1_hstop.campaign_shapes()
    mesh = meshio.read(vtk_out.grain_shapes(tmp_path / "shapes.vtu", shapes))
    polygons = np.concatenate([block.data for block in mesh.cells if block.type == "polygon"])
    assert len(polygons) == len(shapes)
    factors = cell_values(mesh, "elliptic_factor")
    assert {1.0, 1.25, 1.5, 2.0} <= set(factors)
    assert cell_values(mesh, "shape")[factors == 1.0].tolist() == [vtk_out.SHAPES["regular"]]
    same(cell_values(mesh, "shape_id"), np.arange(len(shapes)))
    axes = {code: name for name, code in vtk_out.VERTEX_AXES.items()}
    for cell, diameter, factor, axis in zip(polygons, cell_values(mesh, "diameter"), factors,
                                            cell_values(mesh, "vertex_axis")):
        x, y = mesh.points[cell, 0], mesh.points[cell, 1]
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        assert area > 0  # counter-clockwise
        assert math.isclose(math.sqrt(4 * area / math.pi), diameter, rel_tol=1e-12)
        # the polygon of the factor and the vertex placement: its aspect, in the body frame
        reference = elliptic_polygon(len(cell), factor, diameter, vertex_axis=axes[axis])
        assert np.ptp(x) / np.ptp(y) == pytest.approx(np.ptp(reference[:, 0]) / np.ptp(reference[:, 1]), rel=1e-9)


def test_hstop_points_and_trials_are_those_of_the_csv_files(tmp_path):
    protocols = {code: read_hstop(directory) for code, directory in enumerate(HSTOP_DIRECTORIES)}
    points = meshio.read(vtk_out.hstop_points(tmp_path / "points.vtu", protocols))
    trials = meshio.read(vtk_out.hstop_trials(tmp_path / "trials.vtu", protocols))
    brackets = [(code, row) for code, directory in enumerate(HSTOP_DIRECTORIES)
                for row in csv_rows(directory / "hstop.csv")]
    tried = [(code, row) for code, directory in enumerate(HSTOP_DIRECTORIES)
             for row in csv_rows(directory / "trials.csv")]
    assert len(points.points) == len(brackets) > 0 and len(trials.points) == len(tried) > 0
    same(points.point_data["protocol"], [code for code, _ in brackets])
    for column, name in (("angle_deg", "angle_deg"), ("h_stop_low", "h_stop_low"), ("h_stop_high", "h_stop_high"),
                         ("h_stop", "h_stop")):
        same(points.point_data[name], [float(row[column]) for _, row in brackets])
    same(points.points[:, 0], [float(row["angle_deg"]) for _, row in brackets])
    bracketed = points.point_data["bracketed"] == 1
    same(points.points[bracketed, 1], points.point_data["h_stop"][bracketed])
    assert np.all(np.isfinite(points.points))
    same(trials.point_data["protocol"], [code for code, _ in tried])
    same(trials.point_data["verdict"], [vtk_out.VERDICTS[row["verdict"]] for _, row in tried])
    for column in ("angle_deg", "height", "mean_velocity", "launch_velocity", "observed"):
        same(trials.point_data[column], [float(row[column]) for _, row in tried])


def test_profiles_carry_every_array_of_their_npz(tmp_path):
    rows = [row for row in read_rows(paths.runs_csv()) if paths.profile_npz(row["name"]).exists()]
    assert rows
    drawn = []
    for row in rows:
        with np.load(paths.profile_npz(row["name"])) as data:
            profile = {name: data[name] for name in data.files if name != "units"}
        drawn.append((row, profile, profile["solid_fraction"] > 0))
    directory = tmp_path / "profiles"
    (directory / "stale.vtu").parent.mkdir()
    (directory / "stale.vtu").write_text("")
    vtm = vtk_out.profile_lines(directory, drawn)
    blocks = ET.parse(vtm).getroot().find("vtkMultiBlockDataSet")
    assert [block.get("name") for block in blocks] == [row["name"] for row in rows]
    assert sorted(path.stem for path in directory.glob("*.vtu")) == sorted(row["name"] for row in rows)
    for block, (row, profile, in_bed) in zip(blocks, drawn):
        mesh = meshio.read(vtm.parent / block.get("file"))
        n_slabs = len(profile["y"])
        same(mesh.points, np.column_stack((np.zeros(n_slabs), profile["y"], np.zeros(n_slabs))))
        assert [block.type for block in mesh.cells] == ["line"] and len(mesh.cells[0].data) == n_slabs - 1
        for name, values in profile.items():
            got = mesh.point_data[name]
            if values.ndim == 1:
                same(got, values)
            elif values.ndim == 2:  # a vector: (x, y, 0)
                same(got, np.column_stack((values, np.zeros(n_slabs))))
            else:  # the stress: xx, xy, yx, yy
                same(got, values.reshape(n_slabs, 4))
                same(got[:, 1], values[:, 0, 1])
        same(mesh.point_data["in_bed"], in_bed)
        for name in vtk_out.RUN_PARAMETERS:
            same(mesh.point_data[name], np.full(n_slabs, float(row[name])))


def test_master_curve_points_are_the_fitted_runs_with_their_columns(tmp_path):
    rows = read_rows(paths.runs_csv())
    fitted = [{**row, "mu_w_over_mu_pw": wall_ratio(row)} for shape in ("elongated", "regular")
              for factor in sorted({r["elliptic_factor"] for r in rows if r["shape"] == shape})
              for row in partition_runs(rows, shape=shape, elliptic_factor=factor)[0]]
    assert fitted
    coordinates = [(row["mu_w_over_mu_pw"], row["slip_number"]) for row in fitted]
    mesh = meshio.read(vtk_out.runs_points(tmp_path / "master.vtu", fitted, coordinates))
    same(mesh.points[:, :2], coordinates)
    raw = {row["name"]: row for row in csv_rows(paths.runs_csv())}
    numeric = [column for column in raw[fitted[0]["name"]] if column not in ("name", "run_id", "shape")]
    assert set(numeric) | {"shape", "mu_w_over_mu_pw"} == set(mesh.point_data)
    for column in numeric:
        text = [raw[row["name"]][column] for row in fitted]
        same(mesh.point_data[column], [{"True": 1.0, "False": 0.0}.get(value, value) for value in text])
    same(mesh.point_data["shape"], [vtk_out.SHAPES[row["shape"]] for row in fitted])
    same(mesh.point_data["mu_w_over_mu_pw"], [float(raw[row["name"]]["mu_w"]) / float(raw[row["name"]]["mu_pw"])
                                               for row in fitted])


def test_snapshot_exports_a_flowing_bed_with_its_contacts(tmp_path):
    assert paths.SNAPSHOT.stat().st_size < SNAPSHOT_BYTES
    frame, config_toml, provenance = read_snapshot(paths.SNAPSHOT)
    assert "angle_deg = 29.0" in config_toml and provenance["git_commit"]
    scale = math.sqrt(9.81 * float(np.mean(frame.diameters)))
    assert np.mean(frame.velocities[:, 0]) > scale  # flowing: <v_x> above sqrt(g d)
    pvd = vtk_out.snapshot_series(tmp_path / "snapshot", frame)
    files = [dataset.get("file") for dataset in ET.parse(pvd).getroot().iter("DataSet")]
    assert files == ["frame_000000.vtu", "base_000000.vtu", "contacts_000000.vtu"]
    bodies = meshio.read(pvd.parent / files[0])
    assert sum(len(block.data) for block in bodies.cells) == frame.n_bodies
    order = np.argsort(cell_values(bodies, "id"))
    same(cell_values(bodies, "velocity")[order], np.column_stack((frame.velocities, np.zeros(frame.n_bodies))))
    same(cell_values(bodies, "omega")[order], frame.omegas)
    same(len(bodies.points), len(frame.local_vertices))
    contacts = meshio.read(pvd.parent / files[2])
    assert len(contacts.cells[0].data) == frame.n_contacts > frame.n_bodies
    same(cell_values(contacts, "normal_force"), frame.contact_impulses[:, 0] / frame.dt)
    same(cell_values(contacts, "tangential_force"), frame.contact_impulses[:, 1] / frame.dt)

"""The figures' data as VTK files for ParaView, written into ``figures/out/vtk/`` by the figure scripts.

Every file is an unstructured grid (``.vtu``, z = 0) written with meshio; a
``.vtm`` multi-block file groups the files of one figure's runs, by run name.
Text columns become integer codes, listed here and in docs/vtk.md:

* ``protocol``: 0 from rest (tilted from rest), 1 from flow (the stopping protocol);
* ``verdict``: :data:`VERDICTS` (0 at rest, 1 flowing, 2 slowing);
* ``shape``: :data:`SHAPES` (0 regular, 1 elongated); ``vertex_axis``: 0 minor, 1 major;
* booleans: 0 or 1.

Vectors get a zero z component (3 components); the 2 x 2 stress of a profile is
flattened to 4 components (xx, xy, yx, yy).
"""
import math
import xml.etree.ElementTree as ET

import meshio
import numpy as np

from granular_slip.analysis.hstop import AT_REST, FLOWING, SLOWING
from granular_slip.io.atomic import atomic_write
from granular_slip.io.vtk import export_vtk

VERDICTS = {AT_REST: 0, FLOWING: 1, SLOWING: 2}
SHAPES = {"regular": 0, "elongated": 1}
VERTEX_AXES = {"minor": 0, "major": 1}
#: The runs.csv columns written as constant point data beside a run's profiles.
RUN_PARAMETERS = ("elliptic_factor", "mu_pw", "mu_p", "angle_deg", "height", "length", "gravity", "density",
                  "steady", "flowing")


def write_mesh(path, mesh):
    """Write a meshio Mesh as ``.vtu`` atomically (parent directories created); print and return the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as temporary:
        meshio.write(temporary, mesh, file_format="vtu")
    print(f"wrote {path}")
    return path


def point_cloud(path, coordinates, point_data):
    """Write points as vertex cells.

    Parameters
    ----------
    path : pathlib.Path
        The ``.vtu`` file.
    coordinates : ndarray of shape (n_points, 2)
        x and y of each point (z = 0).
    point_data : dict of str to ndarray of shape (n_points,) or (n_points, 2)
        Numbers or booleans; 2-component arrays become 3-component vectors.
    """
    coordinates = np.asarray(coordinates, dtype=float).reshape(-1, 2)
    cells = [("vertex", np.arange(len(coordinates))[:, None])]
    data = {name: _vtk_array(values) for name, values in point_data.items()}
    return write_mesh(path, meshio.Mesh(_xyz(coordinates), cells, point_data=data))


def hstop_points(path, protocols):
    """The h_stop brackets of every protocol as one point cloud.

    A point sits at (theta [deg], h / d): the bracket's midpoint, or its observed end
    when the bracket is open (as Fig. 1 draws it).

    Parameters
    ----------
    path : pathlib.Path
    protocols : dict of int to list of HStopPoint
        The points of each protocol code (0 from rest, 1 from flow).
    """
    points = [(code, p) for code, chosen in protocols.items() for p in chosen]
    drawn = [p.h_stop if p.bracketed else (p.low if math.isinf(p.high) else p.high) for _, p in points]
    return point_cloud(path, [(p.angle_deg, h) for (_, p), h in zip(points, drawn)], {
        "angle_deg": [p.angle_deg for _, p in points],
        "h_stop_low": [p.low for _, p in points],
        "h_stop_high": [p.high for _, p in points],
        "h_stop": [p.h_stop for _, p in points],
        "protocol": [code for code, _ in points],
        "bracketed": [p.bracketed for _, p in points],
        "low_is_firm": [p.low_is_firm for _, p in points],
        "n_trials": [len(p.trials) for _, p in points],
    })


def hstop_trials(path, protocols):
    """Every h_stop trial of every protocol as one point cloud at (theta [deg], H / d).

    Parameters
    ----------
    path : pathlib.Path
    protocols : dict of int to list of HStopPoint
    """
    trials = [(code, t) for code, chosen in protocols.items() for p in chosen for t in p.trials]
    return point_cloud(path, [(t.angle_deg, t.height) for _, t in trials], {
        "angle_deg": [t.angle_deg for _, t in trials],
        "height": [t.height for _, t in trials],
        "verdict": [VERDICTS[t.verdict] for _, t in trials],
        "mean_velocity": [t.mean_velocity for _, t in trials],
        "launch_velocity": [t.launch_velocity for _, t in trials],
        "observed": [t.observed for _, t in trials],
        "protocol": [code for code, _ in trials],
    })


def grain_shapes(path, shapes):
    """Grain shapes as polygon cells side by side along x, two diameters apart.

    Parameters
    ----------
    path : pathlib.Path
    shapes : list of dict
        Each with ``vertices`` (ndarray of shape (n_vertices, 2), centroid at the origin [m]),
        ``shape`` ("regular" or "elongated"), ``elliptic_factor``, ``vertex_axis`` ("minor" or
        "major") and ``diameter`` (area-equivalent [m]). Cell data: ``shape_id`` (the index in
        ``shapes``), ``shape``, ``elliptic_factor``, ``vertex_axis``, ``n_vertices``, ``diameter``.
    """
    pitch = 2.0 * max(s["diameter"] for s in shapes)
    points = np.concatenate([s["vertices"] + (k * pitch, 0.0) for k, s in enumerate(shapes)])
    counts = np.array([len(s["vertices"]) for s in shapes])
    offsets = np.concatenate(([0], np.cumsum(counts)))
    per_shape = {
        "shape_id": np.arange(len(shapes)),
        "shape": np.array([SHAPES[s["shape"]] for s in shapes]),
        "elliptic_factor": np.array([s["elliptic_factor"] for s in shapes], dtype=float),
        "vertex_axis": np.array([VERTEX_AXES[s["vertex_axis"]] for s in shapes]),
        "n_vertices": counts,
        "diameter": np.array([s["diameter"] for s in shapes], dtype=float),
    }
    blocks = [np.flatnonzero(counts == count) for count in np.unique(counts)]
    cells = [("polygon", offsets[chosen, None] + np.arange(counts[chosen[0]])) for chosen in blocks]
    cell_data = {name: [values[chosen] for chosen in blocks] for name, values in per_shape.items()}
    return write_mesh(path, meshio.Mesh(_xyz(points), cells, cell_data=cell_data))


def profile_line(path, row, profile, in_bed):
    """One run's profiles as a polyline along y: points (0, y, 0), one line cell per pair of slabs.

    Point data: every array of ``profile`` (see granular_slip.chute_run.PROFILE_UNITS), ``in_bed``
    (1 below the free surface: the slabs the figures draw), and the :data:`RUN_PARAMETERS` of
    ``row``, constant along the line.

    Parameters
    ----------
    path : pathlib.Path
    row : dict
        The run's runs.csv row.
    profile : dict of str to ndarray of shape (n_slabs, ...)
    in_bed : ndarray of shape (n_slabs,), bool
    """
    y = np.asarray(profile["y"], dtype=float)
    data = {name: _vtk_array(values) for name, values in profile.items()}
    data["in_bed"] = _vtk_array(in_bed)
    data.update({name: np.full(len(y), float(row[name]) if _is_number(row.get(name)) else math.nan)
                 for name in RUN_PARAMETERS})
    lines = np.column_stack((np.arange(len(y) - 1), np.arange(1, len(y))))
    points = np.column_stack((np.zeros_like(y), y))
    return write_mesh(path, meshio.Mesh(_xyz(points), [("line", lines)], point_data=data))


def profile_lines(directory, drawn):
    """Write each run's profiles as ``directory/<name>.vtu`` (`profile_line`) and a ``directory.vtm``
    grouping them by name; other ``.vtu`` files in ``directory`` (of runs no longer drawn) are removed.

    Parameters
    ----------
    directory : pathlib.Path
    drawn : list of (dict, dict, ndarray)
        (runs.csv row, profiles, in-bed mask) of each run.

    Returns
    -------
    pathlib.Path
        The ``.vtm`` file.
    """
    names = [row["name"] for row, _, _ in drawn]
    for stale in directory.glob("*.vtu"):
        if stale.stem not in names:
            stale.unlink()
    for row, profile, in_bed in drawn:
        profile_line(directory / f"{row['name']}.vtu", row, profile, in_bed)
    return multi_block(directory.with_suffix(".vtm"), {name: f"{directory.name}/{name}.vtu" for name in names})


def multi_block(path, files):
    """Write a ``.vtm`` multi-block file of named ``.vtu`` files (paths relative to ``path``)."""
    root = ET.Element("VTKFile", type="vtkMultiBlockDataSet", version="1.0", byte_order="LittleEndian")
    blocks = ET.SubElement(root, "vtkMultiBlockDataSet")
    for index, (name, file) in enumerate(files.items()):
        ET.SubElement(blocks, "DataSet", index=str(index), name=name, file=file)
    ET.indent(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as temporary:
        ET.ElementTree(root).write(temporary, encoding="utf-8", xml_declaration=True)
    print(f"wrote {path}")
    return path


def runs_points(path, rows, coordinates):
    """Runs as a point cloud: every numeric (or boolean) runs.csv column as point data, ``shape``
    coded by :data:`SHAPES`.

    Parameters
    ----------
    path : pathlib.Path
    rows : list of dict
        runs.csv rows.
    coordinates : ndarray of shape (n_rows, 2)
    """
    columns = [name for name in rows[0] if name == "shape" or all(_is_number(row[name]) for row in rows)]
    data = {name: [SHAPES[row[name]] if name == "shape" else row[name] for row in rows] for name in columns}
    return point_cloud(path, coordinates, data)


def snapshot_series(directory, frame):
    """One frame as VTK by `granular_slip.io.vtk.export_vtk` (bodies, walls, contacts, ``run.pvd``)."""
    pvd = export_vtk([frame], directory)
    print(f"wrote {pvd}")
    return pvd


def _is_number(value):
    return isinstance(value, (bool, int, float))


def _vtk_array(values):
    """Booleans as int8, integers as int64, others as float64; (n, 2) padded to (n, 3) with zeros;
    (n, 2, 2) flattened to (n, 4)."""
    array = np.asarray(values)
    if array.dtype == bool:
        array = array.astype(np.int8)
    elif np.issubdtype(array.dtype, np.integer):
        array = array.astype(np.int64)
    else:
        array = array.astype(np.float64)
    if array.ndim == 3:
        return array.reshape(len(array), -1)
    if array.ndim == 2 and array.shape[1] == 2:
        return np.column_stack((array, np.zeros(len(array), dtype=array.dtype)))
    return array


def _xyz(xy):
    """(n, 2) -> (n, 3) with z = 0."""
    xy = np.asarray(xy, dtype=float)
    return np.column_stack((xy, np.zeros(len(xy))))

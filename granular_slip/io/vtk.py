"""VTK export of frames for ParaView, and PNG pictures of a frame.

`export_vtk` writes, for frame ``i``, three unstructured grids (z = 0):

* ``frame_<i:06d>.vtu``: one polygon cell per body; cell data velocity (3
  components) [m/s], speed [m/s], omega [rad/s], id, diameter [m];
* ``base_<i:06d>.vtu``: one line cell per wall, clipped to the bodies; cell data id;
* ``contacts_<i:06d>.vtu``: one line cell per contact, between the centres of the
  two sides (the contact point for a wall side, the periodic image nearest the
  contact otherwise); cell data normal_force, tangential_force [N/m];

and ``run.pvd``, a collection indexing them per time step as parts 0, 1 and 2.
Only `render_png` needs pyvista.
"""
import io
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np

from granular_slip.io.atomic import atomic_write

PVD_NAME = "run.pvd"
_PARTS = ("frame", "base", "contacts")


def export_vtk(frames, directory, wall_extent=None):
    """Write the frames as VTK files and a ``.pvd`` collection indexing them.

    Parameters
    ----------
    frames : sequence of Frame
    directory : str or os.PathLike
        Created if missing; files of earlier exports with the same names are replaced.
    wall_extent : (float, float), optional
        x-range [m] over which walls are drawn. Default: [0, periodic_length] if
        the frame is periodic, else the extent of the bodies along each wall.

    Returns
    -------
    pathlib.Path
        The ``.pvd`` file.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    collection = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    datasets = ET.SubElement(collection, "Collection")
    for index, frame in enumerate(frames):
        meshes = (_bodies_mesh(frame), _walls_mesh(frame, wall_extent), _contacts_mesh(frame))
        for part, (stem, mesh) in enumerate(zip(_PARTS, meshes)):
            name = f"{stem}_{index:06d}.vtu"
            with atomic_write(directory / name) as temporary:
                meshio.write(temporary, mesh, file_format="vtu")
            ET.SubElement(datasets, "DataSet", timestep=repr(float(frame.time)), group="", part=str(part), file=name)
    ET.indent(collection)
    pvd = directory / PVD_NAME
    with atomic_write(pvd) as temporary:
        ET.ElementTree(collection).write(temporary, encoding="utf-8", xml_declaration=True)
    return pvd


def _points(xy):
    """(n, 2) -> (n, 3) with z = 0."""
    return np.column_stack((xy, np.zeros(len(xy))))


def _bodies_mesh(frame):
    """Polygons, one "polygon" block per vertex count, cell data aligned to the blocks."""
    counts = np.diff(frame.vertex_offsets)
    blocks = [np.flatnonzero(counts == count) for count in np.unique(counts)]
    cells = [("polygon", frame.vertex_offsets[bodies, None] + np.arange(counts[bodies[0]])) for bodies in blocks]
    per_body = {
        "velocity": _points(frame.velocities),
        "speed": np.hypot(frame.velocities[:, 0], frame.velocities[:, 1]),
        "omega": frame.omegas,
        "id": np.arange(frame.n_bodies),
        "diameter": frame.diameters,
    }
    cell_data = {name: [values[bodies] for bodies in blocks] for name, values in per_body.items()}
    return meshio.Mesh(_points(frame.world_vertices()), cells, cell_data=cell_data)


def _walls_mesh(frame, wall_extent):
    """Each wall line as a segment: over ``wall_extent`` in x, else over the bodies."""
    points, normals = frame.wall_points, frame.wall_normals
    tangents = np.column_stack((-normals[:, 1], normals[:, 0]))
    if wall_extent is None and frame.periodic_length is not None:
        wall_extent = (0.0, frame.periodic_length)
    if wall_extent is None:
        along = np.einsum("wvk,wk->wv", frame.world_vertices()[None] - points[:, None], tangents)
        ends = np.column_stack((along.min(axis=1), along.max(axis=1)))
    else:
        if np.any(np.abs(tangents[:, 0]) < 1e-12):
            raise ValueError("wall_extent is an x-range: it cannot clip a vertical wall")
        ends = (np.asarray(wall_extent)[None, :] - points[:, :1]) / tangents[:, :1]
    segments = points[:, None] + ends[:, :, None] * tangents[:, None]
    lines = np.arange(2 * len(points)).reshape(-1, 2)
    return meshio.Mesh(
        _points(segments.reshape(-1, 2)), [("line", lines)], cell_data={"id": [np.arange(len(points))]}
    )


def _contacts_mesh(frame):
    """Contacts as segments between ``point - arm`` of their two sides."""
    ends = frame.contact_points[:, None] - frame.contact_arms
    lines = np.arange(2 * frame.n_contacts).reshape(-1, 2)
    forces = frame.contact_impulses / frame.dt
    return meshio.Mesh(
        _points(ends.reshape(-1, 2)),
        [("line", lines)],
        cell_data={"normal_force": [forces[:, 0]], "tangential_force": [forces[:, 1]]},
    )


def render_png(frame, path, color_by="speed"):
    """Save an off-screen picture of one frame: polygons coloured by a cell array, walls in black.

    Parameters
    ----------
    frame : Frame
    path : str or os.PathLike
        The PNG file, written atomically.
    color_by : {"speed", "omega", "diameter", "id", "velocity"}
        The cell array of ``frame_<i>.vtu`` giving the colours.
    """
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista  # pictures only: export_vtk does not need pyvista

    pyvista.OFF_SCREEN = True
    bodies = pyvista.from_meshio(_bodies_mesh(frame))
    if color_by not in bodies.cell_data:
        raise ValueError(f"color_by = {color_by!r} is not allowed: must be one of {', '.join(bodies.cell_data)}")
    plotter = pyvista.Plotter(off_screen=True, window_size=(1600, 900))
    try:
        plotter.set_background("white")
        plotter.add_mesh(bodies, scalars=color_by, cmap="viridis", scalar_bar_args={"vertical": True})
        plotter.add_mesh(pyvista.from_meshio(_walls_mesh(frame, None)), color="black", line_width=4)
        plotter.view_xy()
        image = io.BytesIO()
        plotter.screenshot(image)
    finally:
        plotter.close()
    with atomic_write(path) as temporary:
        temporary.write_bytes(image.getvalue())

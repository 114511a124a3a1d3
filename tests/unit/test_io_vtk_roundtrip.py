"""The VTK export reads back in pyvista with the frames' geometry and data; pictures are drawn."""
import numpy as np
import pytest
from _io_frames import SPACING, synthetic_frames

from granular_slip.io.vtk import export_vtk, render_png

pyvista = pytest.importorskip("pyvista")

VERTEX_COUNTS = (5, 5, 6, 5, 3, 5, 5)


def read_parts(pvd):
    reader = pyvista.get_reader(pvd)
    for index in range(reader.number_time_points):
        reader.set_active_time_point(index)
        yield reader.active_time_value, reader.read()


def cell_points(mesh, cell):
    return np.asarray(mesh.get_cell(cell).points)[:, :2]


@pytest.fixture(params=[True, False], ids=["periodic", "bounded"])
def exported(request, tmp_path):
    frames = synthetic_frames(3, periodic=request.param, vertex_counts=VERTEX_COUNTS)
    return frames, list(read_parts(export_vtk(frames, tmp_path / "vtk")))


def test_pvd_indexes_bodies_base_and_contacts_per_frame(exported, tmp_path):
    frames, parts = exported
    assert [time for time, _ in parts] == [frame.time for frame in frames]
    assert all(blocks.n_blocks == 3 for _, blocks in parts)
    assert sorted(path.name for path in (tmp_path / "vtk").iterdir()) == sorted(
        ["run.pvd"] + [f"{stem}_{i:06d}.vtu" for stem in ("frame", "base", "contacts") for i in range(3)]
    )


def test_bodies_are_polygons_with_their_vertices_and_data(exported):
    frames, parts = exported
    for frame, (_, blocks) in zip(frames, parts):
        bodies = blocks[0]
        assert bodies.n_cells == frame.n_bodies
        assert set(bodies.cell_data) >= {"velocity", "speed", "omega", "id", "diameter"}
        vertices = frame.world_vertices()
        assert np.array_equal(bodies.points[:, :2], vertices) and not bodies.points[:, 2].any()
        ids = bodies.cell_data["id"]
        assert sorted(ids) == list(range(frame.n_bodies))
        for cell, body in enumerate(ids):
            start, stop = frame.vertex_offsets[body], frame.vertex_offsets[body + 1]
            assert np.array_equal(cell_points(bodies, cell), vertices[start:stop])
        assert np.array_equal(bodies.cell_data["velocity"][:, :2], frame.velocities[ids])
        assert np.allclose(bodies.cell_data["speed"], np.linalg.norm(frame.velocities[ids], axis=1), rtol=1e-14)
        assert np.array_equal(bodies.cell_data["omega"], frame.omegas[ids])
        assert np.array_equal(bodies.cell_data["diameter"], frame.diameters[ids])


def test_base_is_a_segment_over_the_bodies_or_the_period(exported):
    frames, parts = exported
    for frame, (_, blocks) in zip(frames, parts):
        base = cell_points(blocks[1], 0)
        x = frame.world_vertices()[:, 0]
        expected = (0.0, frame.periodic_length) if frame.periodic_length else (x.min(), x.max())
        assert np.allclose(sorted(base[:, 0]), expected, rtol=0, atol=1e-15) and not base[:, 1].any()


def test_contacts_join_the_centres_and_carry_forces(exported):
    frames, parts = exported
    for frame, (_, blocks) in zip(frames, parts):
        contacts = blocks[2]
        assert contacts.n_cells == frame.n_contacts
        forces = frame.contact_impulses / frame.dt
        assert np.array_equal(contacts.cell_data["normal_force"], forces[:, 0])
        assert np.array_equal(contacts.cell_data["tangential_force"], forces[:, 1])
        for cell, (body0, body1) in enumerate(frame.contact_bodies):
            segment = cell_points(contacts, cell)
            assert np.linalg.norm(segment[1] - segment[0]) < 1.5 * SPACING
            start = frame.contact_points[cell] if body0 < 0 else frame.positions[body0]
            if body1 > body0:
                assert np.allclose(segment, [start, frame.positions[body1]], rtol=0, atol=1e-15)


def test_render_png_draws_a_non_uniform_picture(tmp_path):
    from PIL import Image

    path = tmp_path / "frame.png"
    render_png(synthetic_frames(1, vertex_counts=VERTEX_COUNTS)[0], path)
    assert path.read_bytes().startswith(b"\x89PNG")
    pixels = np.asarray(Image.open(path).convert("RGB"))
    assert pixels.size > 0 and len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10
    assert sorted(tmp_path.iterdir()) == [path]


def test_render_png_rejects_an_unknown_colouring(tmp_path):
    with pytest.raises(ValueError, match="color_by = 'pressure'"):
        render_png(synthetic_frames(1)[0], tmp_path / "frame.png", color_by="pressure")

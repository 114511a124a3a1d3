"""Synthetic seeded Frames for the io tests: a row of polygons on a base at y = 0."""
import numpy as np

from granular_slip.frame import Frame

SPACING = 1.2e-3  # distance between neighbouring centres [m]


def synthetic_frames(n_frames=3, *, seed=0, periodic=True, vertex_counts=(5,) * 7):
    """Frames of ``len(vertex_counts)`` polygons in a row, with five contacts.

    The contacts are bodies (0, 1), (1, 2), (2, 3), the base with body 0 and,
    when periodic, the last body with the periodic image of body 0 (else (3, 4)).

    Returns
    -------
    list of Frame
    """
    rng = np.random.default_rng(seed)
    counts = np.asarray(vertex_counts)
    n_bodies = len(counts)
    phis = [2 * np.pi * np.arange(count) / count for count in counts]
    diameters = rng.uniform(0.9e-3, 1.1e-3, n_bodies)
    local_vertices = np.concatenate(
        [d / 2 * np.column_stack((np.cos(phi), np.sin(phi))) for d, phi in zip(diameters, phis)]
    )
    masses = 1000.0 * np.pi * diameters**2 / 4
    periodic_length = n_bodies * SPACING if periodic else None
    last_pair = (n_bodies - 1, 0) if periodic else (3, 4)
    pairs = np.array([(0, 1), (1, 2), (2, 3), (-1, 0), last_pair], dtype=np.int64)
    frames = []
    for index in range(n_frames):
        positions = np.column_stack(
            ((np.arange(n_bodies) + 0.5) * SPACING, np.full(n_bodies, 0.6e-3))
        ) + rng.normal(0.0, 1e-5, (n_bodies, 2))
        images = positions[np.maximum(pairs, 0)]
        if periodic:
            images[4, 1] += (periodic_length, 0.0)
        points = images.mean(axis=1)
        points[3] = (positions[0, 0], 0.0)
        images[3, 0] = points[3]
        normals = images[:, 1] - images[:, 0]
        normals[3] = (0.0, 1.0)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        frames.append(
            Frame(
                time=0.01 * index,
                dt=1e-4,
                positions=positions,
                angles=rng.uniform(-np.pi, np.pi, n_bodies),
                velocities=rng.normal(0.0, 0.05, (n_bodies, 2)),
                omegas=rng.normal(0.0, 10.0, n_bodies),
                masses=masses,
                inertias=masses * diameters**2 / 8,
                diameters=diameters,
                vertex_offsets=np.concatenate(([0], np.cumsum(counts))).astype(np.int64),
                local_vertices=local_vertices,
                wall_points=np.array([[0.0, 0.0]]),
                wall_normals=np.array([[0.0, 1.0]]),
                periodic_length=periodic_length,
                contact_bodies=pairs,
                contact_points=points,
                contact_normals=normals,
                contact_impulses=np.column_stack((rng.uniform(0, 1e-6, 5), rng.normal(0, 1e-7, 5))),
                contact_arms=points[:, None] - images,
            )
        )
    return frames

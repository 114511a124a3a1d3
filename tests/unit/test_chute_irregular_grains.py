"""A chute of irregular grains: every body of its scene is its own pentagon."""
import numpy as np

from granular_slip.chute import chute_scene
from granular_slip.config import RunConfig

RUN = {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1}


def _body_shapes(**particles):
    """Each body's sorted edge lengths over its diameter, a rotation- and size-free signature of its shape
    (ndarray of shape (n_bodies, n_vertices) [1])."""
    config = RunConfig.from_dict({"particles": {"shape": "elongated", "elliptic_factor": 1.5} | particles,
                                  "chute": {"height": 5.0, "length": 5.0}, "run": RUN})
    scene = chute_scene(config).compiled()
    offsets = scene.vertex_offsets
    edges = []
    for body in range(len(offsets) - 1):
        v = scene.local_vertices[offsets[body]:offsets[body + 1]]
        edges.append(np.sort(np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)) / scene.diameters[body])
    return np.array(edges)


def test_chute_of_irregular_grains_has_a_distinct_shape_per_body():
    shapes = _body_shapes(vertex_phase="random", elliptic_factor_spread=0.2)
    assert len(shapes) > 20
    gaps = np.max(np.abs(shapes[:, None, :] - shapes[None, :, :]), axis=2)
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() > 1e-6


def test_chute_without_the_keys_has_one_shape():
    shapes = _body_shapes()
    np.testing.assert_allclose(shapes, np.broadcast_to(shapes[0], shapes.shape), rtol=1e-12)

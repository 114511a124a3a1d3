"""The relative alert hands the solver every point whose contact law a step needs: audited
against a wide fixed-alert detection of each step's starting configuration (every left-out
point must satisfy its law with zero impulse, so the step also solves the wide problem)."""
import numpy as np
import pytest

from granular_slip import Simulation, simulation
from granular_slip.contact import ContactDetector
from granular_slip.contact.audit import audited_step
from tests.conftest import deposit_scene

N_STEPS = 150


def agitated_bed():
    """A settled bed sheared at 300 1/s, moving at 3 m/s, with 0.3 m/s and 300 rad/s of noise."""
    sim = Simulation(deposit_scene(n_columns=10, n_rows=6, seed=4), dt=1e-4)
    sim.run(400)
    rng = np.random.default_rng(5)
    n = sim.n_bodies
    sim._state[:n, 0] = 3.0 + 300.0 * sim.positions[:, 1] + rng.normal(0.0, 0.3, n)
    sim._state[:n, 1] = rng.normal(0.0, 0.3, n)
    sim._state[:n, 2] = rng.normal(0.0, 300.0, n)
    return sim


def audit(sim):
    s = sim.scene
    wide = ContactDetector(s.local_vertices, s.vertex_offsets, s.wall_points, s.wall_normals, s.periodic_length)
    reach = float(np.min(s.diameters))
    return np.concatenate([audited_step(sim, wide, reach) for _ in range(N_STEPS)]) / reach


def test_no_point_left_out_needed_an_impulse():
    margins = audit(agitated_bed())
    assert margins.size > 1000  # many points within a diameter were left to the audit
    assert margins.min() >= 0.0


def test_the_audit_finds_the_contacts_a_fixed_small_alert_misses(monkeypatch):
    # the same bed with the alert held at its floor (2 % d_min): grains close on unseen points
    monkeypatch.setattr(simulation, "ALERT_HORIZON_STEPS", 0.0)
    assert np.count_nonzero(audit(agitated_bed()) < 0) > 10

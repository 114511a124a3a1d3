"""A tipping impact on the base wall: a body turning about one vertex A lands on the
next vertex B. With e = 0 and B sticking, the impulse at B has no moment about B and A
lifts off, so the angular momentum about B is kept:

    (I_G + m a.b) omega- = (I_G + m |b|^2) omega+,

a and b the vectors from the centroid to A and B (for a regular pentagon rolling onto
its next vertex a.b = R^2 cos 72 deg, the classical ratio). With a low friction B slides:
the impact still dissipates and |r_t| = mu r_n at B, and the Coulomb-sliding impulse
follows from u_n+ = 0 with r_t = +-mu r_n.

The base is the wall y = 0 with normal +y; the tangent of a contact is t = (-n_y, n_x)
(``granular_slip.solver.reference.contact_operator``), t = -x on the base.
"""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.geometry import regular_polygon, rotate
from tests.conftest import DIAMETER, GRAVITY

# Gravity turns the body by g/R dt ~ 1.5e-2 rad/s per step against omega ~ 30-60 rad/s, so
# across the two or three steps of the impact it changes omega by ~0.1 %.
DT = 2e-6
SOLVER = SolverSettings(tolerance=1e-10, max_iterations=2000)

SHAPES = {
    "pentagon": regular_polygon(5, DIAMETER),
    # lying on its long side, it lands standing on the short one
    "block": np.array([[-0.7, -0.35], [0.7, -0.35], [0.7, 0.35], [-0.7, 0.35]]) * DIAMETER,
}


def turning_onto_next_vertex(shape, *, pivot, omega, lead_deg, friction):
    """The body with vertex ``pivot`` (A) on the base, turning clockwise about it at
    ``omega`` < 0, the face from A to the next vertex B ``lead_deg`` above the base."""
    vertices = SHAPES[shape]
    edge = vertices[(pivot + 1) % len(vertices)] - vertices[pivot]
    angle = -np.arctan2(edge[1], edge[0]) + np.radians(lead_deg)  # the face A->B lands along +x
    centre = -rotate(vertices[pivot:pivot + 1], angle)[0]  # A at the origin
    scene = Scene(gravity=(0.0, -GRAVITY))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    scene.add_polygon(vertices, tuple(centre), angle=angle, velocity=(-omega * centre[1], omega * centre[0]),
                      omega=omega, density=1000.0, material="grain")
    scene.contact_law("grain", "base", friction=friction)
    return Simulation(scene, dt=DT, solver=SOLVER)


def vertex_contacts(sim, angle):
    """{vertex index: ((r_n, r_t), arm)} of the base contacts of the last step, detected at ``angle``."""
    walls = np.flatnonzero(sim.contacts.bodies[:, 0] < 0)
    corners = rotate(sim.scene.local_vertices, angle)
    found = {}
    for k in walls:
        distance = np.linalg.norm(corners - sim.contacts.arms[k, 1], axis=1)
        # a contact point lies within a fraction of its gap of its vertex; vertices are 0.68 d apart or more
        assert distance.min() < 0.1 * DIAMETER
        found[int(np.argmin(distance))] = (sim.impulses[k].copy(), sim.contacts.arms[k, 1].copy())
    return found


def body_state(sim):
    return dict(v=sim.velocities[0].copy(), omega=sim.omegas[0], energy=sim.kinetic_energy(), angle=sim.angles[0])


def impact(sim, pivot, max_steps=5000):
    """Step through the landing of B = pivot + 1. The impact is the run of steps whose normal
    impulse at B exceeds ten times the weight's m g dt. Returns the states before and after
    it and, per impact step, the impulses at A and B and the arm of B."""
    lead = (pivot + 1) % sim.scene.local_vertices.shape[0]
    none = (np.zeros(2), None)
    weight_step = sim.masses[0] * GRAVITY * DT
    before, steps = None, []
    for _ in range(max_steps):
        state = body_state(sim)
        sim.step()
        contacts = vertex_contacts(sim, state["angle"])
        at_b, arm_b = contacts.get(lead, none)
        if at_b[0] > 10 * weight_step:
            before = state if before is None else before
            steps.append((contacts.get(pivot, none)[0], at_b, arm_b))
        elif before is not None:
            return before, body_state(sim), steps
    raise AssertionError(f"no impact at vertex {lead} within {max_steps} steps")


@pytest.mark.parametrize("shape, pivot, omega", [("pentagon", 3, -40.0), ("block", 1, -30.0)])
def test_sticking_impact_keeps_angular_momentum_about_the_new_vertex(shape, pivot, omega):
    friction = 1.0
    sim = turning_onto_next_vertex(shape, pivot=pivot, omega=omega, lead_deg=10.0, friction=friction)
    vertices = sim.scene.local_vertices
    a, b = vertices[pivot], vertices[(pivot + 1) % len(vertices)]
    m, inertia = sim.masses[0], sim.scene.inertias[0]
    expected = (inertia + m * a @ b) / (inertia + m * b @ b)
    before, after, steps = impact(sim, pivot)
    assert 1 <= len(steps) <= 3
    # A clean turn about A up to the impact: A at rest under the body. The solver stops a
    # contact point at the step's start configuration, and the arm turns by omega dt within
    # the step, so A moves at up to omega^2 |a| dt at the step's end (measured 0.45-0.6 of it).
    arm_a = rotate(a[None], before["angle"])[0]
    velocity_a = before["v"] + before["omega"] * np.array([-arm_a[1], arm_a[0]])
    assert np.linalg.norm(velocity_a) < before["omega"] ** 2 * np.linalg.norm(a) * DT
    for at_a, at_b, _ in steps:
        assert at_a[0] == 0.0  # A lifts off as B lands
        assert abs(at_b[1]) < friction * at_b[0]  # B sticks
    # after the impact the body turns about B
    arm_b = rotate(b[None], after["angle"])[0]
    velocity_b = after["v"] + after["omega"] * np.array([-arm_b[1], arm_b[0]])
    assert np.linalg.norm(velocity_b) < after["omega"] ** 2 * np.linalg.norm(b) * DT
    # 1 %: gravity acts during the 2-3 impact steps (~0.1 %, see DT); measured 0.13 % low
    # (pentagon: 0.5004 for 0.5010) and 0.07 % low (block: 0.6995 for 0.7)
    assert after["omega"] / before["omega"] == pytest.approx(expected, rel=1e-2)
    # the energy about the pivots, I_A omega-^2/2 -> I_B omega+^2/2 (measured 0.27 % and 0.15 % low)
    energy_ratio = expected**2 * (inertia + m * b @ b) / (inertia + m * a @ a)
    assert after["energy"] / before["energy"] == pytest.approx(energy_ratio, rel=1e-2)


def test_regular_pentagon_ratio_is_the_classical_one():
    vertices = SHAPES["pentagon"]
    radius2 = vertices[3] @ vertices[3]
    assert vertices[3] @ vertices[4] == pytest.approx(radius2 * np.cos(np.radians(72.0)), rel=1e-12)


def sliding_impact(m, inertia, velocity, omega, arm, friction):
    """Velocity and angular velocity after a sliding impact at ``arm`` on the base (normal +y):
    u_n+ = 0 and r_t = s mu r_n, s the sign of the sticking impulse's r_t."""
    n, t = np.array([0.0, 1.0]), np.array([-1.0, 0.0])
    zxa = np.array([-arm[1], arm[0]])
    rows = np.array([[*n, zxa @ n], [*t, zxa @ t]])  # u = rows @ (v_x, v_y, omega)
    inverse_mass = np.diag([1 / m, 1 / m, 1 / inertia])
    W = rows @ inverse_mass @ rows.T
    state = np.array([*velocity, omega])
    u = rows @ state
    stick = np.linalg.solve(W, -u)
    assert abs(stick[1]) > friction * stick[0]  # the impact slides
    s = np.sign(stick[1])
    r_n = -u[0] / (W[0, 0] + s * friction * W[0, 1])
    new = state + inverse_mass @ rows.T @ np.array([r_n, s * friction * r_n])
    return new[:2], new[2]


def test_sliding_impact_dissipates_at_the_coulomb_bound():
    friction = 0.1  # below the 0.46 the sticking impact needs at B
    sim = turning_onto_next_vertex("pentagon", pivot=3, omega=-40.0, lead_deg=10.0, friction=friction)
    before, after, steps = impact(sim, 3)
    assert after["energy"] < 0.5 * before["energy"]  # measured 0.234
    for at_a, at_b, _ in steps:
        assert at_a[0] == 0.0
        assert abs(at_b[1]) == pytest.approx(friction * at_b[0], rel=1e-9)
    velocity, omega = sliding_impact(sim.masses[0], sim.scene.inertias[0], before["v"], before["omega"],
                                     steps[0][2], friction)
    # The changes across the impact, to 1 % of them: the weight's m g dt per step is 7e-4 of the
    # impulse (measured: omega 71.30 -> 9.001 rad/s for 9.072, 0.11 % of the change; v 0.1 %).
    change = velocity - before["v"]
    assert after["omega"] - before["omega"] == pytest.approx(omega - before["omega"], rel=1e-2)
    assert np.linalg.norm(after["v"] - before["v"] - change) < 1e-2 * np.linalg.norm(change)

"""Bodies on a frictional base wall under tilted gravity, compared with statics and
rigid-body mechanics: a pentagon at rest carries its weight components, a pentagon or
a block reaches the sliding threshold tan(theta) = mu or the tipping threshold (weight
over the downhill vertex) first, and a layer of pentagons under a heavy block never
draws more than mu_pw of its normal force from the base.

Chute convention: the base is the wall y = 0 with normal +y, gravity is
(g sin(theta), -g cos(theta)), so downhill is +x. The tangent of a contact is
t = (-n_y, n_x) (``granular_slip.solver.reference.contact_operator``), so on the base
t = -x and the impulse on the grain is r_n n + r_t t.
"""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.geometry import regular_polygon, rotate
from tests.conftest import DIAMETER, GRAVITY

DT = 1e-4
# tight enough that the statics below hold to ~1e-12 of the weight
SOLVER = SolverSettings(tolerance=1e-10, max_iterations=20000)


def rectangle(width, height):
    """Counter-clockwise rectangle [m] centred on the origin."""
    w, h = width / 2, height / 2
    return np.array([[-w, -h], [w, -h], [w, h], [-w, h]])


SHAPES = {"pentagon": regular_polygon(5, DIAMETER), "block": rectangle(0.7 * DIAMETER, 1.4 * DIAMETER)}


def chute_gravity(angle_deg):
    theta = np.radians(angle_deg)
    return np.array([GRAVITY * np.sin(theta), -GRAVITY * np.cos(theta)])


def on_face(scene, vertices, x, *, density, material):
    """Add ``vertices`` at angle 0 with their lowest face on the base at abscissa x."""
    return scene.add_polygon(vertices, (x, -vertices[:, 1].min()), density=density, material=material)


def one_body(shape, angle_deg, friction):
    scene = Scene(gravity=tuple(chute_gravity(angle_deg)))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    on_face(scene, SHAPES[shape], 0.0, density=1000.0, material="grain")
    scene.contact_law("grain", "base", friction=friction)
    return Simulation(scene, dt=DT, solver=SOLVER)


def base_impulses(sim):
    """(normal r_n, impulse on the grain as a vector) of every base contact of the last step."""
    walls = sim.contacts.bodies[:, 0] < 0
    normals = sim.contacts.normals[walls]
    tangents = np.column_stack((-normals[:, 1], normals[:, 0]))
    r = sim.impulses[walls]
    return r, r[:, :1] * normals + r[:, 1:] * tangents


def downhill_support(vertices):
    """Index of the downhill (+x) vertex of the lowest face, and tan(theta_tip): the
    horizontal distance from the centroid to that vertex over the centroid's height
    above the face (the weight's line of action passes the vertex at theta_tip)."""
    bottom = np.flatnonzero(np.isclose(vertices[:, 1], vertices[:, 1].min(), rtol=0, atol=1e-12 * DIAMETER))
    k = bottom[np.argmax(vertices[bottom, 0])]
    return k, vertices[k, 0] / -vertices[k, 1]


def thresholds_deg(shape, friction):
    """(sliding, tipping) threshold angles [deg] of a body resting on its face."""
    return np.degrees(np.arctan(friction)), np.degrees(np.arctan(downhill_support(SHAPES[shape])[1]))


def test_tipping_thresholds_of_the_shapes():
    # regular pentagon on a face: half the face over the apothem, tan(pi/5); block: width/height
    assert thresholds_deg("pentagon", 0.5)[1] == pytest.approx(36.0, abs=1e-9)
    assert thresholds_deg("block", 0.5)[1] == pytest.approx(np.degrees(np.arctan(0.5)), abs=1e-9)


@pytest.mark.parametrize("angle_deg, friction", [(10, 0.5), (25, 0.6), (30, 1.0)])
def test_pentagon_at_rest_carries_its_weight_components(angle_deg, friction):
    """Below both thresholds (36 deg tipping, atan(mu) sliding) the pentagon neither
    rotates nor drifts, and each step the base gives it exactly -m g dt."""
    sim = one_body("pentagon", angle_deg, friction)
    start, angle = sim.positions.copy(), sim.angles.copy()
    expected = -sim.masses[0] * chute_gravity(angle_deg) * DT
    errors = []

    def record(s):
        _, on_grain = base_impulses(s)
        errors.append(np.abs(on_grain.sum(axis=0) - expected) / np.abs(expected))

    stats = sim.run(2000, callback=record)  # 0.2 s
    # solved to 1e-10: measured within 5e-12 (normal) and 1.2e-11 (tangential) relative
    assert np.max(errors) < 1e-9
    assert np.abs(sim.positions - start).max() < 1e-10
    assert np.abs(sim.angles - angle).max() < 1e-10
    assert stats.n_unconverged == 0


CASES = [(shape, friction) for shape in sorted(SHAPES) for friction in (0.3, 0.6, 1.0)]
SLIDES_FIRST = [case for case in CASES if thresholds_deg(*case)[0] + 1 < thresholds_deg(*case)[1]]
TIPS_FIRST = [case for case in CASES if thresholds_deg(*case)[1] + 1 < thresholds_deg(*case)[0]]


def test_the_cases_cover_both_orders():
    assert SLIDES_FIRST == [("block", 0.3), ("pentagon", 0.3), ("pentagon", 0.6)]
    assert TIPS_FIRST == [("block", 0.6), ("block", 1.0), ("pentagon", 1.0)]


@pytest.mark.parametrize("shape, friction", CASES)
def test_rests_one_degree_below_the_first_threshold(shape, friction):
    angle_deg = min(thresholds_deg(shape, friction)) - 1.0
    sim = one_body(shape, angle_deg, friction)
    start, angle = sim.positions.copy(), sim.angles.copy()
    stats = sim.run(2000)
    assert np.abs(sim.positions - start).max() < 1e-10
    assert np.abs(sim.angles - angle).max() < 1e-10
    assert stats.n_unconverged == 0


@pytest.mark.parametrize("shape, friction", SLIDES_FIRST)
def test_slides_without_rotating_one_degree_above_the_sliding_threshold(shape, friction):
    angle_deg = thresholds_deg(shape, friction)[0] + 1.0
    sim = one_body(shape, angle_deg, friction)
    n_steps = 1000
    stats = sim.run(n_steps)
    theta = np.radians(angle_deg)
    expected = GRAVITY * (np.sin(theta) - friction * np.cos(theta)) * n_steps * DT
    # two sliding contacts on the face, solved to 1e-10: measured within 4e-14 relative
    assert sim.velocities[0, 0] == pytest.approx(expected, rel=1e-6)
    assert abs(sim.velocities[0, 1]) < 1e-9 * expected
    assert abs(sim.angles[0]) < 1e-10
    assert stats.n_unconverged == 0


@pytest.mark.parametrize("shape, friction", TIPS_FIRST)
def test_tips_about_the_downhill_vertex_one_degree_above_the_tipping_threshold(shape, friction):
    """The body turns about its fixed downhill vertex P, so energy is kept:
    (I_G + m |GP|^2) omega^2 / 2 = m g . (x_G - x_G0), with x_G on the circle about P."""
    angle_deg = thresholds_deg(shape, friction)[1] + 1.0
    sim = one_body(shape, angle_deg, friction)
    vertices = sim.scene.local_vertices
    k, _ = downhill_support(vertices)
    start = sim.positions[0].copy()
    pivot = start + vertices[k]
    m, inertia = sim.masses[0], sim.scene.inertias[0]
    about_pivot = inertia + m * vertices[k] @ vertices[k]
    g = chute_gravity(angle_deg)
    tilts, ratios, pivot_moves, centre_moves = [], [], [], []
    while -sim.angles[0] < 0.3 and sim.step_count < 1000:
        sim.step()
        tilt = -sim.angles[0]  # clockwise, over the downhill vertex
        centre = pivot + rotate((start - pivot)[None], -tilt)[0]
        omega = -np.sqrt(2 * m * g @ (centre - start) / about_pivot)
        tilts.append(tilt)
        ratios.append(sim.omegas[0] / omega)
        pivot_moves.append(np.linalg.norm(sim.positions[0] + rotate(vertices[k:k + 1], sim.angles[0])[0] - pivot))
        centre_moves.append(np.linalg.norm(sim.positions[0] - start))
    assert tilts[-1] >= 0.3  # tips over within 0.1 s
    assert np.all(np.diff(tilts) > 0)
    # Tipping, not sliding: the pivot moves by under 0.2 % of the centroid's displacement
    # (measured 4e-4 to 8e-4: the position update is linear along a curved path; a sliding
    # body moves both alike).
    assert np.max(np.array(pivot_moves) / np.array(centre_moves)) < 2e-3
    # The theta = 1/2 scheme loses energy at first order in dt on the turning contact:
    # omega measured up to 0.24 % low at dt = 1e-4 (pentagon: 0.23 % at tilt 0.2 rad, 0.11 %
    # at dt = 5e-5, 0.06 % at 2.5e-5).
    assert np.abs(np.array(ratios) - 1).max() < 5e-3


# ----------------------------------------------------------- a layer under a block
N_GRAINS = 4
PITCH = 1.2 * DIAMETER  # wider than a pentagon (1.09 d): grains touch the base and the block only


def layer_under_block(angle_deg, *, base_friction, block_friction, sign=1):
    """Four pentagons on their faces under a 4.8 d x 1 d block five times denser,
    gravity tilted by ``angle_deg`` towards ``sign`` x."""
    g = chute_gravity(angle_deg) * (sign, 1)
    scene = Scene(gravity=tuple(g))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    pentagon = SHAPES["pentagon"]
    for k in range(N_GRAINS):
        on_face(scene, pentagon, k * PITCH, density=1000.0, material="grain")
    top = np.ptp(pentagon[:, 1])
    scene.add_polygon(rectangle(N_GRAINS * PITCH, DIAMETER), ((N_GRAINS - 1) * PITCH / 2, top + DIAMETER / 2),
                      density=5000.0, material="block")
    scene.contact_law("grain", "base", friction=base_friction)
    scene.contact_law("block", "base", friction=base_friction)
    scene.contact_law("grain", "grain", friction=0.5)
    scene.contact_law("grain", "block", friction=block_friction)
    return Simulation(scene, dt=DT, solver=SOLVER)


def run_recording_base(sim, n_steps, friction):
    """Run; per step, the largest |r_t| - mu r_n (1 + 1e-9) over the base contacts (<= 0:
    inside the Coulomb cone to rounding) and the traction ratio sum f_x / sum f_y of the
    base on the bodies."""
    excess, ratios = [], []

    def record(s):
        r, on_grain = base_impulses(s)
        excess.append(np.max(np.abs(r[:, 1]) - friction * r[:, 0] * (1 + 1e-9)))
        total = on_grain.sum(axis=0)
        ratios.append(total[0] / total[1])

    stats = sim.run(n_steps, callback=record)
    return stats, np.array(excess), np.array(ratios)


@pytest.mark.parametrize("sign", [1, -1])
def test_layer_and_block_slide_together_at_the_base_friction(sign):
    """25 deg > atan(0.3), grain-block friction 0.5: everything slides on the base as one
    body with a = g (sin theta - mu_pw cos theta) and the base traction saturates at mu_pw."""
    mu = 0.3
    sim = layer_under_block(25.0, base_friction=mu, block_friction=0.5, sign=sign)
    n_steps = 1000
    stats, excess, ratios = run_recording_base(sim, n_steps, mu)
    assert np.all(excess <= 0.0)  # |r_t| <= mu r_n (1 + 1e-9) at every base contact, every step
    assert np.abs(ratios).max() <= mu * (1 + 1e-9)
    # the traction opposes the sliding (uphill) and saturates from the first step on
    assert np.all(-sign * ratios > mu * (1 - 1e-9))
    theta = np.radians(25.0)
    expected = sign * GRAVITY * (np.sin(theta) - mu * np.cos(theta)) * n_steps * DT
    # measured within 5e-15 relative: the grains do not rotate under the block
    assert sim.velocities[:, 0] == pytest.approx(np.full(N_GRAINS + 1, expected), rel=1e-6)
    assert np.abs(sim.omegas).max() < 1e-9 * abs(expected) / DIAMETER
    assert stats.n_unconverged == 0


def test_block_slides_over_a_layer_held_by_the_base():
    """Grain-block friction 0.1 < mu_pw = 0.3: the block slides over the grains with
    a = g (sin theta - 0.1 cos theta) while the base holds the grains, so it carries the
    grains' downhill weight plus the block's sliding friction:
    sum f_x / sum f_y = -(m sin theta + 0.1 M cos theta) / ((m + M) cos theta) < mu_pw."""
    mu, block_mu = 0.3, 0.1
    sim = layer_under_block(25.0, base_friction=mu, block_friction=block_mu)
    n_steps = 150  # 15 ms: the block moves 0.37 d and stays over all four grains
    stats, excess, ratios = run_recording_base(sim, n_steps, mu)
    theta = np.radians(25.0)
    grains, block = sim.masses[:N_GRAINS].sum(), sim.masses[N_GRAINS]
    expected = -(grains * np.sin(theta) + block_mu * block * np.cos(theta)) / ((grains + block) * np.cos(theta))
    assert np.all(excess <= 0.0)
    # solved to 1e-10: measured within 1.2e-10 relative
    assert ratios == pytest.approx(np.full(n_steps, expected), rel=1e-8)
    assert abs(expected) < mu
    assert sim.velocities[N_GRAINS, 0] == pytest.approx(
        GRAVITY * (np.sin(theta) - block_mu * np.cos(theta)) * n_steps * DT, rel=1e-6)
    assert np.abs(sim.velocities[:N_GRAINS]).max() < 1e-9
    assert stats.n_unconverged == 0


def test_tumbling_layer_never_draws_more_than_mu_from_the_base():
    """At 40 deg the pentagons (tipping at 36 deg) roll over under the block: contacts open,
    close and switch between stick and slip, and the Coulomb bound holds throughout. Some
    steps reach the sweep cap (7 of 1500); each local solve projects onto the cone, so the bound holds
    on every step all the same."""
    mu = 0.6
    sim = layer_under_block(40.0, base_friction=mu, block_friction=0.5)
    start = sim.angles.copy()
    _, excess, ratios = run_recording_base(sim, 1500, mu)
    assert np.abs(sim.angles - start)[:N_GRAINS].max() > 1.0  # grains did roll over
    assert np.all(excess <= 0.0)
    assert np.abs(ratios).max() <= mu * (1 + 1e-9)

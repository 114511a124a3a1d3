"""The settings that reproduce LMGC90's conventions: its major-axis pentagon, its 'QM/16' criterion, a
fixed alert and the runaway guard; and that leaving them out changes no existing run."""
import csv
from pathlib import Path

import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.campaign import preset_configs
from granular_slip.chute import chute_simulation
from granular_slip.chute_run import ChuteRun
from granular_slip.config import ConfigError, RunConfig
from granular_slip.geometry import elliptic_polygon, mass_properties
from tests.conftest import DIAMETER, GRAVITY, deposit_scene, square

PAPER_RUNS = Path(__file__).resolve().parents[2] / "data" / "processed" / "paper" / "runs.csv"
RUN = {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1}


def _edges(vertices):
    return np.sort(np.linalg.norm(np.roll(vertices, -1, axis=0) - vertices, axis=1))


def test_major_axis_pentagon_has_vertex_0_on_the_long_axis_and_is_another_shape():
    minor, major = elliptic_polygon(5, 1.5, 1e-3, "minor"), elliptic_polygon(5, 1.5, 1e-3, "major")
    # the same area-equivalent diameter
    area = lambda v: 0.5 * abs(np.dot(v[:, 0], np.roll(v[:, 1], -1)) - np.dot(v[:, 1], np.roll(v[:, 0], -1)))
    assert area(major) == pytest.approx(area(minor), rel=1e-12)
    assert area(major) == pytest.approx(np.pi / 4 * 1e-6, rel=1e-12)
    # vertex 0 on the x (major) axis of the ellipse, as LMGC90's rigidOvoidPolygon, and the minor one's on y
    assert major[0, 1] == pytest.approx(major[:, 1].mean(), abs=1e-15)
    assert abs(minor[0, 0] - minor[:, 0].mean()) < 1e-15
    # not one polygon rotated: the edge lengths differ
    assert not np.allclose(_edges(minor), _edges(major), rtol=1e-3)
    # the minor-axis pentagon has a face along the major axis (it can lie flat on its long side), the
    # major-axis one a face across it (a blunt end opposite a pointed one) and none along it
    along = lambda v: np.abs(np.roll(v, -1, axis=0)[:, 1] - v[:, 1]) < 1e-15
    across = lambda v: np.abs(np.roll(v, -1, axis=0)[:, 0] - v[:, 0]) < 1e-15
    assert along(minor).sum() == 1 and across(minor).sum() == 0
    assert along(major).sum() == 0 and across(major).sum() == 1


def test_regular_polygon_is_one_shape_whichever_the_axis():
    np.testing.assert_allclose(_edges(elliptic_polygon(5, 1.0, 1e-3, "major")),
                               _edges(elliptic_polygon(5, 1.0, 1e-3, "minor")), rtol=1e-12)
    with pytest.raises(ValueError, match="vertex_axis"):
        elliptic_polygon(5, 1.5, 1e-3, "diagonal")


def test_vertex_axis_is_an_elongated_grain_key():
    with pytest.raises(ConfigError, match="particles.vertex_axis"):
        RunConfig.from_dict({"particles": {"shape": "regular", "vertex_axis": "major"}, "run": RUN})
    config = RunConfig.from_dict({"particles": {"shape": "elongated", "elliptic_factor": 1.5,
                                                "vertex_axis": "major"}, "run": RUN})
    scene = chute_simulation(config).scene
    shape = scene.local_vertices[scene.vertex_offsets[0]:scene.vertex_offsets[1]]
    np.testing.assert_allclose(_edges(shape), _edges(elliptic_polygon(5, 1.5, float(scene.diameters[0]), "major")),
                               rtol=1e-9)


def test_leaving_the_settings_out_changes_no_run_id():
    # every paper run's recorded id is its configuration's id today
    recorded = {row["name"]: row["run_id"] for row in csv.DictReader(PAPER_RUNS.open())}
    configs = preset_configs("paper")
    assert recorded and all(configs[name].run_id() == run_id for name, run_id in recorded.items())


def test_alert_and_guard_reach_the_simulation():
    base = {"particles": {"shape": "regular"}, "chute": {"height": 5.0, "length": 5.0}, "run": RUN}
    default = chute_simulation(RunConfig.from_dict(base))
    chosen = chute_simulation(RunConfig.from_dict({**base, "solver": {"alert_scaled": 0.36,
                                                                      "max_displacement": 0.9}}))
    d_min = float(np.min(default.scene.diameters))
    assert default.alert_distance == pytest.approx(0.02 * d_min)
    assert chosen.alert_distance == pytest.approx(0.36 * d_min)
    assert (default.max_displacement, chosen.max_displacement) == (0.5, 0.9)


def _solver(criterion, tolerance):
    return SolverSettings(tolerance=tolerance, criterion=criterion, max_iterations=5000, check_interval=1,
                          skip_zero=False)


def test_qm16_needs_the_quad_norms_and_the_peaks_within_16_666_tolerances():
    # one pile, restored into a simulation of each criterion: the same solve, three stopping rules
    tolerance = 1e-5
    settling = Simulation(deposit_scene(n_columns=6, n_rows=6, seed=3), dt=1e-4, solver=_solver("quad", 1e-8))
    settling.run(400)
    state = settling.checkpoint()
    reports = {}
    for criterion, tol in (("quad", tolerance), ("maxm", 16.666 * tolerance), ("qm16", tolerance)):
        sim = Simulation(deposit_scene(n_columns=6, n_rows=6, seed=3), dt=1e-4, solver=_solver(criterion, tol))
        sim.restore(state)
        reports[criterion] = sim.step()
    assert all(report.converged for report in reports.values())
    # QM/16 stops at the first sweep where both conditions hold, each checked on every sweep
    assert reports["qm16"].iterations == max(reports["quad"].iterations, reports["maxm"].iterations)
    # the norms it reports are the quadratic ones, below the tolerance
    assert max(reports["qm16"].norms) < tolerance


def _stack(contact_configuration, dt=1e-4):
    """Two squares falling and sliding along x onto the base and onto each other, no spin."""
    scene = Scene(gravity=(0.0, -GRAVITY), periodic_length=10 * DIAMETER)
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    scene.add_polygon(square(DIAMETER), (3 * DIAMETER, 0.51 * DIAMETER), velocity=(0.02, -0.05), density=1000.0)
    scene.add_polygon(square(DIAMETER), (3 * DIAMETER, 1.53 * DIAMETER), velocity=(0.02, -0.1), density=1000.0)
    scene.contact_law("grain", "base", friction=0.5)
    scene.contact_law("grain", "grain", friction=0.3)
    return Simulation(scene, dt=dt, solver=SolverSettings(tolerance=1e-12, max_iterations=200),
                      contact_configuration=contact_configuration)


def test_predicted_configuration_is_the_start_one_for_bodies_that_do_not_spin():
    # faces stay parallel, so the (1 - theta) dt shift of every body moves points and gaps linearly,
    # exactly as the start configuration's gap prediction does: the same motion to round-off
    start, predicted = _stack("start"), _stack("predicted")
    for sim in (start, predicted):
        sim.run(200)
    assert start.contacts.n_contacts == predicted.contacts.n_contacts == 4
    assert np.max(np.abs(start.omegas)) < 1e-9 and np.max(np.abs(predicted.omegas)) < 1e-9
    np.testing.assert_allclose(predicted.positions, start.positions, rtol=0, atol=1e-12 * DIAMETER)
    np.testing.assert_allclose(predicted.velocities, start.velocities, rtol=0, atol=1e-9)


def test_predicted_configuration_measures_gaps_where_lmgc90_does():
    # a spinning square: its lowest corner's gap is measured at q + (1 - theta) dt v of the step start
    dt, theta, omega, velocity = 1e-4, 0.5, 40.0, np.array([0.1, -0.2])
    sides = {}
    for configuration in ("start", "predicted"):
        scene = Scene(gravity=(0.0, -GRAVITY))
        scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
        angle, height = 0.3, 0.5 * DIAMETER * (np.cos(0.3) + np.sin(0.3)) + 0.03 * DIAMETER
        scene.add_polygon(square(DIAMETER), (0.0, height), angle=angle, velocity=tuple(velocity), omega=omega,
                          density=1000.0)
        scene.contact_law("grain", "base", friction=0.5)
        sim = Simulation(scene, dt=dt, theta=theta, alert_distance=0.05 * DIAMETER,
                         contact_configuration=configuration)
        sim.step()
        lead = (1.0 - theta) * dt if configuration == "predicted" else 0.0
        a = angle + lead * omega
        rotation = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        corners = square(DIAMETER) @ rotation.T + np.array([0.0, height]) + lead * velocity
        sides[configuration] = (float(np.min(sim.contacts.gaps)), float(corners[:, 1].min()))
    for configuration, (gap, exact) in sides.items():
        assert gap == pytest.approx(exact, abs=1e-12 * DIAMETER), configuration
    # the spin brings the corner down faster than the centre falls: the two configurations differ
    assert sides["start"][0] - sides["predicted"][0] > 1e-3 * DIAMETER


def test_contact_configuration_is_a_solver_key():
    base = {"particles": {"shape": "regular"}, "chute": {"height": 5.0, "length": 5.0}, "run": RUN}
    assert chute_simulation(RunConfig.from_dict(base)).contact_configuration == "start"
    chosen = RunConfig.from_dict({**base, "solver": {"contact_configuration": "predicted"}})
    assert chute_simulation(chosen).contact_configuration == "predicted"
    with pytest.raises(ConfigError, match="solver.contact_configuration"):
        RunConfig.from_dict({**base, "solver": {"contact_configuration": "end"}})
    with pytest.raises(ValueError, match="contact_configuration"):
        _stack("midpoint")


def _tilted(start_at_tilt, tmp_path):
    """A small chute run stepped to the end of its first flow step."""
    solver = {} if start_at_tilt is None else {"start_at_tilt": start_at_tilt}
    config = RunConfig.from_dict({"particles": {"shape": "regular"}, "chute": {"height": 4.0, "length": 5.0},
                                  "solver": {"dt_scaled": 0.02, "tolerance": 1e-3, **solver},
                                  "run": {**RUN, "settle_duration": 0.02}})
    run = ChuteRun(config, tmp_path / f"{start_at_tilt}.h5")
    while run.phase == "settle":
        run._after_step(run.sim.step())
    memory = run.sim.solver.keys.shape[0]
    report = run.sim.step()  # the first flow step
    return memory, report.iterations, run.sim.velocities.copy()


def test_cold_start_at_tilt_forgets_the_deposit_impulses(tmp_path):
    warm_memory, warm_sweeps, warm = _tilted(None, tmp_path)
    cold_memory, cold_sweeps, cold = _tilted("cold", tmp_path)
    # the same deposit (deterministic for the seed), then the memory cleared or kept
    assert warm_memory > 0 and cold_memory == 0
    assert _tilted("warm", tmp_path)[0] == warm_memory
    # from zero impulses the first flow step converges elsewhere (at a loose tolerance, noticeably)
    assert cold_sweeps != warm_sweeps
    assert np.max(np.abs(cold - warm)) > 1e-6

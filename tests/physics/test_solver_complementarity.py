"""After every converged step of a falling, settling pile, the Signorini-Coulomb
residual of the contacts is below the solver tolerance.

Two residuals, both evaluated from the final velocities and impulses (not from
the solver's own bookkeeping): the check-pass norm (the velocity change one more
exact local solve would make at each contact, LMGC90's 'Quad' definition) and
the natural-map residual of De Saxce's form."""
import numpy as np
import pytest

from granular_slip import Simulation, SolverSettings
from granular_slip.solver import local_solve, reference
from granular_slip.solver._nlgs import COLUMN_CN
from tests.conftest import deposit_scene

TOLERANCE = 1e-5


def system_residual(sim):
    """(check-pass, natural-map) residuals, each sqrt(sum |res|^2 / sum |W r|^2)."""
    contacts, rows, pair = sim.contacts, sim.solver.rows, sim.solver.pair
    v = sim._state
    inverse_mass = sim._inverse_mass
    mu = sim.scene.friction[sim._side_materials[contacts.bodies[:, 0]],
                            sim.scene.body_materials[contacts.bodies[:, 1]]]
    residual2 = check2 = wr2 = 0.0
    for k in range(contacts.n_contacts):
        i, j = pair[k]
        G_i, G_j = reference.contact_operator(contacts.normals[k], contacts.arms[k, 0], contacts.arms[k, 1])
        W = (G_i * np.repeat(inverse_mass[i], (2, 1))) @ G_i.T + (G_j * np.repeat(inverse_mass[j], (2, 1))) @ G_j.T
        u = G_j @ v[j] - G_i @ v[i] + np.array([rows[k, COLUMN_CN], 0.0])
        r = sim.impulses[k]
        residual2 += reference.signorini_coulomb_residual(W, u, r, mu[k]) ** 2
        check2 += np.sum((W @ (local_solve(W, u - W @ r, mu[k]) - r)) ** 2)
        wr2 += np.sum((W @ r) ** 2)
    return np.sqrt(check2 / wr2), np.sqrt(residual2 / wr2)


@pytest.mark.parametrize("anderson_memory", [0, 3], ids=["plain", "anderson"])
def test_residual_below_tolerance_after_converged_steps(anderson_memory):
    sim = deposit_scene(n_columns=8, n_rows=5, periodic=True)
    settings = SolverSettings(tolerance=TOLERANCE, max_iterations=20000, anderson_memory=anderson_memory)
    sim = Simulation(sim, dt=1e-4, solver=settings)
    checked = 0
    for step in range(600):
        report = sim.step()
        if step % 25 == 0 and report.converged and sim.impulses.any():
            check, natural = system_residual(sim)
            assert check < TOLERANCE
            # the natural map weighs the same violation with 1/W_nn instead of W:
            # a factor of the Delassus blocks' condition number (< 10 for these grains)
            assert natural < 10 * TOLERANCE
            checked += 1
    assert checked >= 10

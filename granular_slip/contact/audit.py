"""Did a step's detection leave out a contact the solver needed?

A point the step's detection did not hand to the solver received no impulse. The
step then solves the wider problem that includes the point only if the point's
contact law holds with zero impulse at the step's end velocities (see
``solver/_nlgs.pyx``), with g_pred = g + (1 - theta) dt u_n^- its predicted gap:

* e = 0: u_n^+ + max(g_pred, 0) / dt >= 0;
* e > 0: g_pred > 0 (inactive), or u_n^+ + e u_n^- >= 0.

:func:`audited_step` detects each step's starting configuration again with a wide
fixed alert and returns, for every point the step left out, the margin of that
law in length units (dt times the left side): a negative margin is a contact the
step missed.
"""
import numpy as np


def _normal_velocities(velocities, bodies, arms, normals):
    """u_n of each point: body 1's velocity at the point minus body 0's, along the normal [m/s]."""
    padded = np.vstack((velocities, np.zeros((1, 3))))  # a wall side (negative index) is at rest
    relative = np.zeros((bodies.shape[0], 2))
    for k, sign in ((0, -1.0), (1, 1.0)):
        side = padded[np.where(bodies[:, k] >= 0, bodies[:, k], -1)]
        relative += sign * (side[:, :2] + side[:, 2:3] * np.column_stack((-arms[:, k, 1], arms[:, k, 0])))
    return np.einsum("ij,ij->i", relative, normals)


def audited_step(sim, wide_detector, reach):
    """Advance ``sim`` one step; returns the law margins of the points it left out.

    Parameters
    ----------
    sim : Simulation
    wide_detector : ContactDetector
        A second detector of the simulation's bodies (the simulation's own buffers hold the
        step's contacts).
    reach : float
        Fixed alert of the wide detection [m].

    Returns
    -------
    ndarray of shape (n_left_out,)
        dt times the left side of each left-out point's contact law [m]; >= 0 when the step
        needed no impulse there.
    """
    n = sim.n_bodies
    begin = sim._state[:n].copy()
    wide = wide_detector.detect(sim.positions, sim.angles, reach)
    sim.step()
    left_out = ~np.isin(wide.keys, sim.contacts.keys)
    bodies, arms, normals = wide.bodies[left_out], wide.arms[left_out], wide.normals[left_out]
    before = _normal_velocities(begin, bodies, arms, normals)
    after = _normal_velocities(sim._state[:n], bodies, arms, normals)
    restitution = sim.scene.restitution[sim._side_materials[bodies[:, 0]], sim.scene.body_materials[bodies[:, 1]]]
    predicted = wide.gaps[left_out] + (1.0 - sim.theta) * sim.dt * before
    return np.where(restitution == 0.0, sim.dt * after + np.maximum(predicted, 0.0),
                    np.where(predicted > 0.0, predicted, sim.dt * (after + restitution * before)))

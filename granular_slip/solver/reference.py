"""Plain NumPy oracles of the compiled solver kernels, for tests.

They follow the same equations as ``_nlgs.pyx`` written the obvious way:
explicit H matrices per contact instead of packed rows.
"""
import numpy as np


def contact_operator(normal, arm_i, arm_j):
    """H^T blocks of one contact: u = G_j v_j - G_i v_i with v = (v_x, v_y, omega).

    Returns
    -------
    G_i, G_j : ndarray of shape (2, 3)
        Rows map a body's velocity to the (normal, tangential) velocity of its
        material point at the contact.
    """
    n = np.asarray(normal, dtype=float)
    t = np.array([-n[1], n[0]])

    def rows(arm):
        # velocity of the point: v + omega z x arm, z x arm = (-arm_y, arm_x)
        zxa = np.array([-arm[1], arm[0]])
        return np.array([[n[0], n[1], zxa @ n], [t[0], t[1], zxa @ t]])

    return rows(arm_i), rows(arm_j)


def coulomb_cases(W, f, mu):
    """Every case of the local problem u = W r + f that holds exactly.

    Returns a list of (name, r) among 'separate', 'stick', 'slide+', 'slide-'
    whose r satisfies 0 <= r_n, u_n >= 0, r_n u_n = 0 and Coulomb's law.
    Brute-force enumeration used to test the closed-form solver.
    """
    W = np.asarray(W, dtype=float)
    f = np.asarray(f, dtype=float)
    valid = []
    eps = 1e-12 * (1 + np.abs(f).max())
    if f[0] >= -eps:
        valid.append(("separate", np.zeros(2)))
    r = np.linalg.solve(W, -f)
    if r[0] > 0 and abs(r[1]) <= mu * r[0] * (1 + 1e-12):
        valid.append(("stick", r))
    for name, s in (("slide+", 1.0), ("slide-", -1.0)):
        # r_t = s mu r_n and u_n = 0; sliding velocity opposite to r_t
        den = W[0, 0] + s * mu * W[0, 1]
        if den <= 0:
            continue
        rn = -f[0] / den
        r = np.array([rn, s * mu * rn])
        ut = W[1] @ r + f[1]
        if rn >= 0 and s * ut <= eps:
            valid.append((name, r))
    return valid


def signorini_coulomb_residual(W, u, r, mu):
    """Natural-map residual of one contact, in velocity units [m/s].

    ``|W (r - proj_K(r - (u_n + mu |u_t|, u_t) / W_nn))|``: zero exactly when
    (u, r) satisfy the Signorini-Coulomb law (De Saxce's bipotential form).
    """
    rho = 1.0 / W[0, 0]
    y = r - rho * np.array([u[0] + mu * abs(u[1]), u[1]])
    return np.linalg.norm(W @ (r - _project_cone(y, mu)))


def _project_cone(y, mu):
    """Projection of (y_n, y_t) on the Coulomb cone |y_t| <= mu y_n."""
    yn, yt = y
    if abs(yt) <= mu * yn:
        return y.copy()
    if mu * abs(yt) <= -yn:
        return np.zeros(2)
    pn = (yn + mu * abs(yt)) / (1 + mu * mu)
    return np.array([pn, mu * pn * np.sign(yt)])


def gauss_seidel(bodies, normals, arms, offsets_cn, friction, velocities, inverse_mass, impulses, order,
                 n_sweeps):
    """Plain NumPy Gauss-Seidel sweeps (oracle of ``_nlgs.solve`` without its stop test).

    Parameters
    ----------
    bodies : ndarray of shape (n_contacts, 2)
        Rows of ``velocities`` (the static body is the last row).
    normals : ndarray of shape (n_contacts, 2)
    arms : ndarray of shape (n_contacts, 2, 2)
    offsets_cn : ndarray of shape (n_contacts,)
        Signorini offsets c_n [m/s].
    friction : ndarray of shape (n_contacts,)
    velocities : ndarray of shape (n_bodies + 1, 3)
        Velocities including ``impulses``; updated in place.
    inverse_mass : ndarray of shape (n_bodies + 1, 2)
    impulses : ndarray of shape (n_contacts, 2)
        Updated in place.
    order : ndarray of shape (n_contacts,)
    n_sweeps : int
        Sweeps, alternating forward and backward.
    """
    minv = [np.diag([im, im, iI]) for im, iI in inverse_mass]
    ops = [contact_operator(normals[k], arms[k, 0], arms[k, 1]) for k in range(len(bodies))]
    for sweep in range(n_sweeps):
        for k in (order if sweep % 2 == 0 else order[::-1]):
            i, j = bodies[k]
            G_i, G_j = ops[k]
            W = G_i @ minv[i] @ G_i.T + G_j @ minv[j] @ G_j.T
            u = G_j @ velocities[j] - G_i @ velocities[i] + np.array([offsets_cn[k], 0.0])
            f = u - W @ impulses[k]
            new = _local_reference(W, f, friction[k])
            d = new - impulses[k]
            impulses[k] = new
            velocities[j] += minv[j] @ G_j.T @ d
            velocities[i] -= minv[i] @ G_i.T @ d
    return velocities, impulses


def _local_reference(W, f, mu):
    """The first valid case of :func:`coulomb_cases` in the solver's order of preference."""
    cases = dict(coulomb_cases(W, f, mu))
    for name in ("separate", "stick"):
        if name in cases:
            return cases[name]
    r_stick = np.linalg.solve(W, -f)
    first, second = ("slide+", "slide-") if r_stick[1] >= 0 else ("slide-", "slide+")
    for name in (first, second):
        if name in cases:
            return cases[name]
    return np.array([-f[0] / W[0, 0], 0.0])


def anderson_gauss_seidel(bodies, normals, arms, offsets_cn, friction, velocities, inverse_mass, impulses, order,
                          n_sweeps, memory, period=1):
    """Plain NumPy restarted Anderson extrapolation of forward Gauss-Seidel sweeps (oracle of
    ``_nlgs.solve`` with an ``_nlgs.Anderson``, without its stop test).

    Every ``period`` sweeps, with x the impulses the sweeps started from, g their result and
    f = g - x: if |f| grew since the last extrapolation the history restarts from (x, g);
    otherwise x <- g - dG gamma with gamma the least-squares solution of dF gamma = f
    (normal equations, Tikhonov weight 1e-10 of their trace) over the last ``memory``
    differences dF, dG of the history, clipped to r_n >= 0, |r_t| <= mu r_n, unless
    |dG gamma| > 1000 |f|, which restarts the history too. The velocities are recomputed
    from the impulses.

    Parameters
    ----------
    As :func:`gauss_seidel` (``velocities`` and ``impulses`` updated in place), and
    memory : int
        Differences kept, >= 1.
    period : int
        Sweeps between two extrapolations, >= 1.
    """
    minv = [np.diag([im, im, iI]) for im, iI in inverse_mass]
    ops = [contact_operator(normals[k], arms[k, 0], arms[k, 1]) for k in range(len(bodies))]
    base = velocities.copy()
    for k, (i, j) in enumerate(bodies):
        base[j] -= minv[j] @ ops[k][1].T @ impulses[k]
        base[i] += minv[i] @ ops[k][0].T @ impulses[k]

    def velocities_of(r):
        v = base.copy()
        for k, (i, j) in enumerate(bodies):
            v[j] += minv[j] @ ops[k][1].T @ r[k]
            v[i] -= minv[i] @ ops[k][0].T @ r[k]
        return v

    x = impulses.copy()
    history_f, history_g, f_norm_last = [], [], None
    for sweep in range(n_sweeps):
        gauss_seidel(bodies, normals, arms, offsets_cn, friction, velocities, inverse_mass, impulses, order, 1)
        if (sweep + 1) % period or sweep + 1 == n_sweeps:
            continue
        g = impulses.ravel().copy()
        f = g - x.ravel()
        if f_norm_last is not None and f @ f > f_norm_last:
            history_f, history_g = [], []
        f_norm_last = f @ f
        history_f = (history_f + [f])[-(memory + 1):]
        history_g = (history_g + [g])[-(memory + 1):]
        if len(history_f) < 2:
            x = impulses.copy()
            continue
        d_f = np.diff(np.array(history_f), axis=0).T
        d_g = np.diff(np.array(history_g), axis=0).T
        gram = d_f.T @ d_f
        gamma = np.linalg.solve(gram + 1e-10 * np.trace(gram) * np.eye(gram.shape[0]), d_f.T @ f)
        if np.sum((d_g @ gamma) ** 2) > 1000.0 ** 2 * (f @ f):
            history_f, history_g = [f], [g]
            x = impulses.copy()
            continue
        mixed = (g - d_g @ gamma).reshape(-1, 2)
        normal = np.maximum(mixed[:, 0], 0.0)
        x = np.column_stack([normal, np.clip(mixed[:, 1], -friction * normal, friction * normal)])
        impulses[:] = x
        velocities[:] = velocities_of(x)
    return velocities, impulses

"""A second-order finish? One Newton step on the reduced Delassus system of the sweeps' active set.

Every ``--stride``-th contact problem of the 407-grain chute (``solver_steps.py``) is solved
with the extrapolated sweeps (Anderson, memory 3, every second sweep) to each tolerance of
``--tolerances`` and then to 1e-8 (the reference). Per tolerance it prints the sweeps, how many
contacts are in another state of the Coulomb law than in the reference (open, sticking, sliding),
and the outcome of one Newton step from there: the sweeps' closed contacts held at u_n = 0, the
sticking ones at u_t = 0, the sliding ones at r_t = s mu r_n, solved by sparse LU (a relative
shift of 1e-9 on the diagonal) and by the dense minimum-norm least-squares solution: the linear
residual, the contacts whose law the step violates, then the sweeps 'Quad' 1e-4 needs from the Newton step's
impulses against those it needs from the sweeps' own. Also the rank of the reduced system at the
reference's active set, the part of the sweeps' residual at 1e-4 that the system cannot remove
(outside its range), and the cost of one assembly and factorisation in sweeps of the same process.

    python bench/active_set_finish.py --steps 300 --stride 15
"""
import argparse
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from solver_steps import captured_problems
from granular_slip.solver import SolverSettings, _nlgs
from granular_slip.solver.nlgs import iterate

# columns of a packed contact row (``_nlgs``)
NX, NY, AI, BI, AJ, BJ, MU = 0, 1, 2, 3, 4, 5, 10
RN, RT, CN, ACTIVE = _nlgs.COLUMN_RN, _nlgs.COLUMN_RT, _nlgs.COLUMN_CN, _nlgs.COLUMN_ACTIVE
EXTRAPOLATED = dict(anderson_memory=3, anderson_period=2, max_iterations=20000)
OPEN, STICK, SLIDE = 0, 1, 2


def contact_operator(rows, pair, inverse_mass):
    """H of shape (2 n_contacts, 3 n_velocity_rows), u = H v (normal rows 2k, tangent rows 2k + 1),
    and the diagonal of M^-1 of shape (3 n_velocity_rows,)."""
    m, nv = rows.shape[0], inverse_mass.shape[0]
    i, j = pair[:, 0], pair[:, 1]
    nx, ny = rows[:, NX], rows[:, NY]
    columns = np.stack([3 * j, 3 * j + 1, 3 * j + 2, 3 * i, 3 * i + 1, 3 * i + 2], 1)
    normal = np.stack([nx, ny, rows[:, AJ], -nx, -ny, -rows[:, AI]], 1)
    tangent = np.stack([-ny, nx, rows[:, BJ], ny, -nx, -rows[:, BI]], 1)
    H = sp.csr_matrix((np.stack([normal, tangent], 1).reshape(-1),
                       (np.repeat(np.arange(2 * m), 6), np.stack([columns, columns], 1).reshape(-1))),
                      shape=(2 * m, 3 * nv))
    return H, np.repeat(inverse_mass, [2, 1], axis=1).reshape(-1)


def law_states(rows):
    """OPEN, STICK or SLIDE per contact from its impulses (sliding: |r_t| within 1e-6 of mu r_n)."""
    rn, rt, mu = rows[:, RN], rows[:, RT], rows[:, MU]
    closed = (rows[:, ACTIVE] == 1.0) & (rn > 0.0)
    return np.where(closed, np.where(np.abs(rt) >= mu * rn * (1.0 - 1e-6), SLIDE, STICK), OPEN)


def reduced_system(rows, H, minv, velocities, states):
    """(A, b, equations): A d = b holds u_n = 0 on closed contacts and u_t = 0 on sticking ones,
    with r_t = s mu r_n on sliding ones (their impulses put on the cone edge first)."""
    m = rows.shape[0]
    slide = states == SLIDE
    sign = np.sign(rows[:, RT])
    edge = np.zeros((m, 2))
    edge[slide, 1] = sign[slide] * rows[slide, MU] * rows[slide, RN] - rows[slide, RT]
    v = velocities.reshape(-1) + minv * (H.T @ edge.reshape(-1))
    offset = np.zeros(2 * m)
    offset[0::2] = rows[:, CN]
    u = H @ v + offset
    equations = np.zeros(2 * m, dtype=bool)
    equations[0::2] = states != OPEN
    equations[1::2] = states == STICK
    slope = sp.diags(np.repeat(np.where(slide, sign * rows[:, MU], 0.0), 2) * np.tile([1.0, 0.0], m))
    shift = sp.eye(2 * m, k=1, format="csr")   # row 2k takes row 2k + 1
    columns = (H + slope @ shift @ H)[equations]
    A = (H[equations] @ sp.diags(minv) @ columns.T).tocsc()
    return A, -u[equations], equations, edge


def newton_step(rows, H, minv, velocities, states, method):
    """Impulses and velocities after one step on the reduced system, solved by sparse LU
    (``method`` 'lu') or by the dense minimum-norm least-squares solution ('lstsq');
    relative linear residual."""
    A, b, equations, edge = reduced_system(rows, H, minv, velocities, states)
    if method == "lu":
        d = spla.splu(A + 1e-9 * A.diagonal().mean() * sp.identity(A.shape[0], format="csc")).solve(b)
    else:
        d = np.linalg.lstsq(A.toarray(), b, rcond=None)[0]
    flat = np.zeros(2 * rows.shape[0])
    flat[equations] = d
    delta = flat.reshape(-1, 2) + edge
    slide = states == SLIDE
    delta[slide, 1] = edge[slide, 1] + np.sign(rows[slide, RT]) * rows[slide, MU] * delta[slide, 0]
    rows = rows.copy()
    rows[:, [RN, RT]] += delta
    velocities = velocities + (minv * (H.T @ delta.reshape(-1))).reshape(velocities.shape)
    return rows, velocities, np.linalg.norm(A @ d - b) / max(np.linalg.norm(b), 1e-300)


def violations(rows, H, velocities):
    """Contacts the Signorini-Coulomb law rejects after a Newton step: negative normal impulse,
    outside the cone, an open contact approaching, a sliding one moving with its friction."""
    u = H @ velocities.reshape(-1)
    un, ut = u[0::2] + rows[:, CN], u[1::2]
    rn, rt, mu, active = rows[:, RN], rows[:, RT], rows[:, MU], rows[:, ACTIVE] == 1.0
    scale_r, scale_u = max(np.abs(rn).max(), 1e-300), max(np.abs(u).max(), 1e-300)
    return int(np.sum(active & ((rn < -1e-9 * scale_r) | (np.abs(rt) > mu * rn + 1e-9 * scale_r)
                                | ((rn <= 0.0) & (un < -1e-9 * scale_u))
                                | ((np.abs(rt) >= mu * rn * (1 - 1e-6)) & (rn > 0) & (rt * ut > 1e-9 * scale_u)))))


def solved(problem, tolerance):
    """(rows, velocities, report) of the extrapolated sweeps from the problem's start."""
    rows0, pair, velocities0, inverse_mass, order = problem
    rows, velocities = rows0.copy(), velocities0.copy()
    report = iterate(SolverSettings(tolerance=tolerance, **EXTRAPOLATED), rows, pair, velocities, inverse_mass, order)
    return rows, velocities, report


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="default steps run to capture problems")
    parser.add_argument("--stride", type=int, default=15, help="keep every this many steps' problem")
    parser.add_argument("--tolerances", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4])
    args = parser.parse_args(argv)
    problems = captured_problems(407, args.steps, args.stride)
    print(f"N = 407: {len(problems)} problems; per tolerance: sweeps, contacts in another law state than at "
          "1e-8, Newton step by LU and by least squares (linear residual, contacts violating the law, "
          "sweeps to 1e-4 after it) | sweeps to 1e-4 from the sweeps' own impulses")
    for q, problem in enumerate(problems):
        _, pair, _, inverse_mass, order = problem
        H, minv = contact_operator(problem[0], pair, inverse_mass)
        reference = law_states(solved(problem, 1e-8)[0])
        line = [f"{q:2d} contacts {problem[0].shape[0]}, closed {np.sum(reference != OPEN)}"]
        for tolerance in args.tolerances:
            rows, velocities, report = solved(problem, tolerance)
            states = law_states(rows)
            outcome = []
            for method in ("lu", "lstsq"):
                rows_n, velocities_n, residual = newton_step(rows, H, minv, velocities, states, method)
                rejected = violations(rows_n, H, velocities_n)
                after = iterate(SolverSettings(tolerance=1e-4, **EXTRAPOLATED), rows_n, pair, velocities_n,
                                inverse_mass, order).iterations
                outcome.append(f"{method} {residual:.2f} {rejected} {after}")
            own = iterate(SolverSettings(tolerance=1e-4, **EXTRAPOLATED), rows, pair, velocities, inverse_mass,
                          order).iterations
            line.append(f"{tolerance:g}: {report.iterations} sw, {np.sum(states != reference)} other, Newton "
                        f"{', '.join(outcome)} | {own}")
        tic = time.perf_counter()
        rows, velocities, report = solved(problem, 1e-4)
        per_sweep = (time.perf_counter() - tic) / report.iterations
        states = law_states(rows)
        tic = time.perf_counter()
        A, b, _, _ = reduced_system(rows, H, minv, velocities, states)
        spla.splu(A + 1e-9 * A.diagonal().mean() * sp.identity(A.shape[0], format="csc"))
        factorised = time.perf_counter() - tic
        dense = A.toarray()
        outside = np.linalg.norm(dense @ np.linalg.lstsq(dense, b, rcond=None)[0] - b) / np.linalg.norm(b)
        line.append(f"system {A.shape[0]} rank {np.linalg.matrix_rank(dense)}, residual outside its range "
                    f"{outside:.2f}, assembly + LU {1e3 * factorised:.1f} ms = {factorised / per_sweep:.0f} sweeps")
        print(" | ".join(line), flush=True)


if __name__ == "__main__":
    main()

"""The closed-form local Signorini-Coulomb solver against brute-force enumeration
of the separate / stick / slide cases, and the compiled sweep against NumPy."""
import numpy as np
import pytest

from granular_slip.solver import local_solve, reference


def random_delassus(rng):
    a = rng.normal(size=(2, 2))
    return a @ a.T + 0.1 * np.eye(2)


@pytest.mark.parametrize("mu", [0.0, 0.1, 0.3, 0.8, 2.0])
def test_local_solver_matches_enumeration(rng, mu):
    unique = 0
    for _ in range(3000):
        W = random_delassus(rng)
        f = rng.normal(size=2)
        r = local_solve(W, f, mu)
        cases = reference.coulomb_cases(W, f, mu)
        if not cases:
            continue  # ill-posed sliding (large mu |W_nt|): nothing to compare
        # the solution is one of the valid cases
        assert min(np.abs(r - c).max() for _, c in cases) < 1e-9 * (1 + np.abs(r).max())
        if len(cases) == 1:
            unique += 1
            assert r == pytest.approx(cases[0][1], rel=1e-10, abs=1e-12)
        u = W @ r + f
        assert r[0] >= 0 and u[0] >= -1e-12
        assert abs(r[0] * u[0]) < 1e-10
        assert abs(r[1]) <= mu * r[0] * (1 + 1e-12) + 1e-15
    assert unique > 2500


def test_local_solver_cases_are_reached(rng):
    seen = set()
    for _ in range(2000):
        W = random_delassus(rng)
        f = rng.normal(size=2)
        r = local_solve(W, f, 0.3)
        if r[0] == 0:
            seen.add("separate")
        elif abs(abs(r[1]) - 0.3 * r[0]) < 1e-12 * r[0]:
            seen.add("slide")
        else:
            seen.add("stick")
    assert seen == {"separate", "stick", "slide"}

"""Named solver settings chosen on the measured speed/accuracy front (bench/steady_front.py).

Each preset fixes the [solver] keys that trade speed for accuracy: the scaled
time step dt sqrt(g / d_p), the theta of the Moreau-Jean scheme, the
Gauss-Seidel tolerance (LMGC90's 'Quad' norm), the sweep cap and the Anderson
extrapolation. The plain front they
were chosen on is ``data/processed/convergence/steady_front.json``
(``bench/steady_front.py``; table in ``docs/studies/tolerance-and-time-step.md``, figure
``figures/tradeoff.py``). On it, the window averages of the letter's
observables scatter chaotically from run to run (the slip number by ~30 %,
mu_w by ~2.5 %), more than any trend with the tolerance, so the presets are
chosen on what is resolved, under three rules: at most 0.5 % of the steps at
the sweep cap, mean interpenetration below 1e-3 d, and dt sqrt(g/d) <= 0.01
(on the front, at 0.02 a grain faster than about 11 sqrt(g d) moves more than
a quarter of d_min in one step, and at 0.03 and 0.04 on the first step; the
runaway guard, half a diameter relative to the local flow, is in
:class:`granular_slip.Simulation`).

* ``fast``: tolerance 1e-3, the cheapest setting that keeps some hundreds of
  plain sweeps per step (tolerance 1e-2 stops after ~80, fewer than the 200-sweep
  cap under which LMGC90 chutes accelerate artificially);
* ``default``: tolerance 1e-4, LMGC90's usual criterion;
* ``accurate``: tolerance 1e-5, the tightest that leaves fewer than 0.5 % of
  the steps at the cap (1e-6 leaves about 3 %).

Each preset extrapolates the impulses between sweeps (`ANDERSON`): the same
criterion is met in 3.6-5.3 times fewer sweeps and 2-3 times less time, and
no window average moves beyond the replica scatter
(``data/processed/convergence/presets_front.json``). The campaigns and h_stop
brackets run `CAMPAIGN_SOLVER`, plain Gauss-Seidel at ``fast``'s tolerance,
which every stored run of ``data/`` used.
"""
from granular_slip.config import ConfigError, RunConfig

#: Anderson extrapolation of the presets: over 3 past differences, every 2nd sweep.
ANDERSON = {"anderson_memory": 3, "anderson_period": 2}
#: The [solver] keys of the campaigns and h_stop brackets: plain Gauss-Seidel at tolerance 1e-3.
CAMPAIGN_SOLVER = {"dt_scaled": 0.01, "theta": 0.5, "tolerance": 1e-3, "max_iterations": 20000}
#: name: the [solver] keys it sets (the criterion stays the configuration's).
SOLVER_PRESETS = {
    "fast": {**CAMPAIGN_SOLVER, **ANDERSON},
    "default": {"dt_scaled": 0.01, "theta": 0.5, "tolerance": 1e-4, "max_iterations": 20000, **ANDERSON},
    "accurate": {"dt_scaled": 0.01, "theta": 0.5, "tolerance": 1e-5, "max_iterations": 50000, **ANDERSON},
}


def with_solver_preset(config, name):
    """``config`` with the [solver] keys of the preset ``name`` (dt given as dt_scaled, the
    Anderson keys the preset's).

    Parameters
    ----------
    config : RunConfig
    name : str
        A key of :data:`SOLVER_PRESETS`.

    Returns
    -------
    RunConfig

    Raises
    ------
    ConfigError
        If ``name`` is not a preset.
    """
    if name not in SOLVER_PRESETS:
        raise ConfigError(f"preset must be one of {', '.join(SOLVER_PRESETS)}, got {name!r}")
    data = config.to_dict()
    solver = {key: value for key, value in data["solver"].items() if key not in ("dt", "dt_scaled")}
    data["solver"] = {**solver, **SOLVER_PRESETS[name]}
    return RunConfig.from_dict(data)


def measured_setting(study, name, *, extrapolated=True):
    """The name of the setting of a front study (``bench/steady_front.py`` output) that has
    exactly the [solver] keys of the preset ``name`` (``extrapolated=False``: without its Anderson
    keys, plain Gauss-Seidel), or None if the front did not measure it."""
    keys = SOLVER_PRESETS[name]
    if not extrapolated:
        keys = {key: value for key, value in keys.items() if key not in ANDERSON}
    for setting, values in study["settings"].items():
        if values == keys:
            return setting
    return None

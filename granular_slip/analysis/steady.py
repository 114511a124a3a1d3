"""Steady state of a chute run, judged from its time series.

Over the final averaging window of duration T (samples at times t):

* velocity drift: the least-squares slope a of the mean velocity v(t) gives
  ``|a| T / max(|<v>|, v_floor)``, with ``v_floor = 0.01 sqrt(g d)``;
* energy drift: the same with the kinetic energy (floor ``1e-4 M g d / 2``);
* momentum balance: in steady, fully developed flow the base carries the
  weight's share along the slope, ``mu_w = tau_w / sigma_w = tan(theta)``;
  its relative error ``|<tau_w> / <sigma_w> / tan(theta) - 1|``. The ratio
  ``<tau_w> / <sigma_w>`` itself is returned as ``traction_ratio``: with the
  base stresses of the chute's series (impulses summed over every step) it is
  the window's effective wall friction mu_w, exact in time.

The run is steady (`is_steady`) when the velocity drift is below 5 %, the
energy drift below twice that (KE ~ v^2) and the momentum balance holds within
5 %. A bed that keeps accelerating (tan(theta) > mu_pw, or theta above the bulk
friction) fails the first two; one that jammed is steady with
``flowing = False``. The 5 % is the bound of beds of some hundreds of grains
over a 3 s window; a smaller cell fluctuates more and a campaign may judge its
runs by a wider bound (``Preset.velocity_drift_bound`` of
:mod:`granular_slip.campaign`).
"""
from dataclasses import asdict, dataclass

import numpy as np

VELOCITY_DRIFT = 0.05
MOMENTUM_BALANCE = 0.05


@dataclass(frozen=True)
class SteadyState:
    """Verdict, the three measures it rests on and the base's traction ratio (dimensionless)."""

    steady: bool
    flowing: bool
    velocity_drift: float
    energy_drift: float
    momentum_balance_error: float
    traction_ratio: float

    def to_dict(self):
        return asdict(self)


def _relative_drift(t, values, floor):
    slope = np.polyfit(t, values, 1)[0]
    return float(abs(slope) * (t[-1] - t[0]) / max(abs(float(np.mean(values))), floor))


def is_steady(velocity_drift, energy_drift, momentum_balance_error, flowing, *,
              velocity_drift_bound=VELOCITY_DRIFT):
    """The steady verdict from its three measures (see the module docstring).

    Parameters
    ----------
    velocity_drift, energy_drift, momentum_balance_error : float
        Relative drifts over the window and the momentum-balance error (dimensionless).
    flowing : bool
        A bed at rest is steady whatever its momentum balance.
    velocity_drift_bound : float
        Bound of the velocity drift, > 0; the energy drift's is twice it.

    Returns
    -------
    bool
    """
    if not velocity_drift_bound > 0:
        raise ValueError(f"velocity_drift_bound must be > 0, got {velocity_drift_bound!r}")
    return bool(velocity_drift < velocity_drift_bound and energy_drift < 2 * velocity_drift_bound
                and (momentum_balance_error < MOMENTUM_BALANCE or not flowing))


def steady_state(time, mean_velocity, kinetic_energy, base_shear, base_normal, *, window, tan_theta,
                 velocity_scale, energy_scale):
    """Judge the final ``window`` seconds of a run.

    Parameters
    ----------
    time, mean_velocity, kinetic_energy, base_shear, base_normal : ndarray of shape (n_samples,)
        [s], [m/s], [J/m], [Pa], [Pa].
    window : float
        Averaging window [s].
    tan_theta : float
        Tangent of the chute angle.
    velocity_scale : float
        sqrt(g d) [m/s].
    energy_scale : float
        M g d [J/m], M the bed's mass per unit depth.

    Returns
    -------
    SteadyState
    """
    time = np.asarray(time)
    last = time >= time[-1] - window * (1 + 1e-9)
    if np.count_nonzero(last) < 3:
        raise ValueError(f"the averaging window of {window} s holds fewer than 3 samples")
    t = time[last]
    v_drift = _relative_drift(t, np.asarray(mean_velocity)[last], 0.01 * velocity_scale)
    e_drift = _relative_drift(t, np.asarray(kinetic_energy)[last], 0.5e-4 * energy_scale)
    normal = float(np.mean(np.asarray(base_normal)[last]))
    shear = float(np.mean(np.asarray(base_shear)[last]))
    ratio = shear / normal if normal > 0 else np.inf
    balance = abs(ratio / tan_theta - 1.0) if tan_theta > 0 else abs(ratio)
    flowing = float(np.mean(np.abs(np.asarray(mean_velocity)[last]))) > 0.01 * velocity_scale
    return SteadyState(steady=is_steady(v_drift, e_drift, balance, flowing), flowing=bool(flowing),
                       velocity_drift=v_drift, energy_drift=e_drift, momentum_balance_error=float(balance),
                       traction_ratio=float(ratio))

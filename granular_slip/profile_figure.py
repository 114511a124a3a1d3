"""The figure of a run's profiles: velocity, solid fraction, rotation, stress ratios, inertial number,
each shaded by its batch-means error when the run file holds it.

Heights are in units of the mean diameter d_p of the configuration. The figure
is drawn with matplotlib's Agg canvas (no pyplot, no display) and written
atomically.
"""
import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from granular_slip.io.atomic import atomic_write

#: The stress-ratio curves: (profile name, legend label).
_RATIOS = (
    ("sxy_over_syy", r"$\sigma_{xy}/\sigma_{yy}$"),
    ("mu_star", r"$\mu^* = \tau / p$"),
    ("sxy_over_syx", r"$\sigma_{xy}/\sigma_{yx}$"),
    ("syy_over_sxx", r"$\sigma_{yy}/\sigma_{xx}$"),
)


def profiles_figure(profiles, units, *, diameter, tan_theta, title):
    """A row of five panels of the profiles against y / d_p.

    Parameters
    ----------
    profiles : dict of str to ndarray
        The ``profiles`` group of a run file: ``y`` (n_slabs,) [m], ``velocity``
        (n_slabs, 2) [m/s], ``solid_fraction``, ``omega`` [rad/s], the four stress
        ratios and ``inertial_number``, each (n_slabs,).
    units : dict of str to str
        Units of the profiles, keyed by name.
    diameter : float
        Mean diameter d_p [m], > 0.
    tan_theta : float
        tan of the chute angle, drawn as a reference on the stress ratios.
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not (math.isfinite(diameter) and diameter > 0):
        raise ValueError(f"profiles_figure: diameter must be > 0 [m], got {diameter!r}")
    height = np.asarray(profiles["y"]) / diameter
    figure = Figure(figsize=(15, 4.8), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(1, 5, sharey=True)
    panels = (
        ("velocity", f"$v_x$ [{units['velocity']}]"),
        ("solid_fraction", r"solid fraction $\phi$"),
        ("omega", rf"$\omega$ [{units['omega']}]"),
    )
    for axis, (name, label) in zip(axes, panels):
        _plot(axis, profiles, name, height)
        axis.set_xlabel(label)
    ratios = axes[3]
    for name, label in _RATIOS:
        _plot(ratios, profiles, name, height, label=label)
    for sign in (1, -1):  # sigma_xy < 0 for flow along +x with compression positive
        ratios.axvline(sign * tan_theta, color="black", linestyle=":", label=r"$\pm\tan\theta$" if sign > 0 else None)
    ratios.set_xlabel("stress ratios")
    ratios.legend(fontsize="small")
    _plot(axes[4], profiles, "inertial_number", height)
    axes[4].set_xlabel("inertial number $I$")
    axes[0].set_ylabel("$y / d_p$")
    for axis in axes:
        axis.grid(alpha=0.3)
    figure.suptitle(title)
    return figure


def _plot(axis, profiles, name, height, label=None):
    """One profile against height (its x component for velocity), shaded by its batch-means error
    ``<name>_sem`` when the run file holds one (those written before the errors do not)."""
    def first(values):
        values = np.asarray(values)
        return values[:, 0] if values.ndim == 2 else values

    values = first(profiles[name])
    line, = axis.plot(values, height, marker=".", label=label)
    if f"{name}_sem" in profiles:
        error = first(profiles[f"{name}_sem"])
        axis.fill_betweenx(height, values - error, values + error, color=line.get_color(), alpha=0.2, linewidth=0)


def write_profiles_figure(run, path):
    """Draw the profiles of a complete run file and write them as a PNG.

    Parameters
    ----------
    run : granular_slip.io.runfile.Run
        Must hold profiles (a complete run).
    path : str or os.PathLike
        The PNG file, written atomically.

    Raises
    ------
    ValueError
        If the run holds no profiles.
    """
    if run.profiles is None:
        raise ValueError(f"{run.path}: the run holds no profiles (status {run.provenance.get('status')!r})")
    config = run.config
    units = {key.split("/", 1)[1]: value for key, value in run.units.items() if key.startswith("profiles/")}
    title = (f"run {run.run_id}: theta = {config.chute.angle_deg:g} deg, mu_pw = {config.base.friction:g}, "
             f"{config.particles.shape} {config.particles.n_vertices}-gons")
    figure = profiles_figure(run.profiles, units, diameter=config.particles.diameter,
                             tan_theta=math.tan(math.radians(config.chute.angle_deg)), title=title)
    with atomic_write(path) as temporary:
        figure.savefig(temporary, format="png", dpi=120)

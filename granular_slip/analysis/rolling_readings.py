"""The rolling and sliding parts of the slip at the base, under several readings of the letter.

The letter splits the slip velocity at the base into rolling and sliding,
``v_rolling = omega d_p / 2`` "computing the velocity at the center of gravity
of the first particle", and states ``v_rolling < 0.1 v_sliding``. Its words
leave open which grains count, whether omega is signed, and where the sliding
velocity is taken; `rolling_readings` measures each reading of `ROLLING_READINGS`.

Sign convention. With omega counter-clockwise positive, the material point
of a grain at ``r`` from its centre moves at ``v + omega z x r``, whose x part
is ``v_x - omega r_y``. The point half a diameter below the centre,
``r = (0, -d/2)``, moves at ``v_x + omega d / 2``: the sliding velocity of a
grain on the base. The rolling speed is then ``-omega d / 2`` and
``v_sliding = v_x - v_rolling``. Check: a disc rolling without sliding to
+x has ``omega < 0`` and ``v_x = -omega d / 2``.

Grains and slabs:

* touching: the grains with at least one contact with the base of positive
  normal impulse in the frame, each counted once, the rule of
  :class:`granular_slip.sampling.wall.WallSlip` (which keeps it inside its
  ``compute`` and has no helper to import, so it is written out here);
* first slab: the grains whose centre lies at a height in ``[0, band d)``
  above the base, d the mass-weighted mean diameter of the frame's grains.

``touching_contact`` averages over the pressing contact points, so a grain
standing on a face (two points) counts twice; ``WallSlip.v_sliding`` averages
each grain's points first.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

from granular_slip.io.atomic import atomic_write
from granular_slip.io.runfile import load_run

#: The readings: key -> how v_rolling and v_sliding are taken (<.> a plain mean over the grains).
ROLLING_READINGS = {
    "touching_signed": "grains touching the base: v_rolling = <-omega d/2>, v_sliding = <v_x + omega d/2>",
    "touching_abs": "grains touching the base: v_rolling = <|omega| d/2>, v_sliding = <v_x - |omega| d/2>",
    "touching_contact": "grains touching the base: v_rolling = <-omega d/2>, v_sliding = mean over the "
                        "pressing base contact points of v_x - omega (y_contact - y_centre)",
    "slab_signed": "grains of the first slab: v_rolling = <-omega d/2>, v_sliding = <v_x + omega d/2>",
    "slab_abs": "grains of the first slab: v_rolling = <|omega| d/2>, v_sliding = <v_x - |omega| d/2>",
    "profile": "mass-weighted profile of the first slab: v_rolling = -omega_m d/2, v_sliding = v_m - v_rolling, "
               "with v_m, omega_m the mass-weighted means and d the mean diameter",
}
#: Tolerance on the base normal being +y.
_NORMAL_TOLERANCE = 1e-12


def _base_height(frame):
    """Height of the base, wall 0, after checking that its normal is +y [m]."""
    normal = frame.wall_normals[0]
    if abs(normal[0]) > _NORMAL_TOLERANCE or abs(normal[1] - 1.0) > _NORMAL_TOLERANCE:
        raise ValueError(f"rolling_readings: wall 0 must be the base, of normal +y; got normal {tuple(normal)}")
    return float(frame.wall_points[0, 1])


def _split(velocities_x, rolling):
    """(v_slip, v_rolling, v_sliding) of grains of x velocities and rolling speeds [m/s].

    The plain mean of ``v_x - rolling`` per grain equals the difference of the means.
    """
    v_slip, v_rolling = float(np.mean(velocities_x)), float(np.mean(rolling))
    return v_slip, v_rolling, v_slip - v_rolling


def _frame_samples(frame, band):
    """(v_slip, v_rolling, v_sliding) [m/s] of every reading in one frame; readings without grains are absent."""
    height = frame.positions[:, 1] - _base_height(frame)
    pressing = (frame.contact_bodies[:, 0] == -1) & (frame.contact_impulses[:, 0] > 0)
    diameter = float(np.sum(frame.masses * frame.diameters) / np.sum(frame.masses))
    vx, omega, d = frame.velocities[:, 0], frame.omegas, frame.diameters
    touching = np.unique(frame.contact_bodies[pressing, 1])
    slab = np.flatnonzero((height >= 0) & (height < band * diameter))
    samples = {}
    for name, grains in (("touching", touching), ("slab", slab)):
        if grains.size:
            samples[f"{name}_signed"] = _split(vx[grains], -0.5 * omega[grains] * d[grains])
            samples[f"{name}_abs"] = _split(vx[grains], 0.5 * np.abs(omega[grains]) * d[grains])
    if touching.size:
        bodies = frame.contact_bodies[pressing, 1]
        material = vx[bodies] - omega[bodies] * (frame.contact_points[pressing, 1] - frame.positions[bodies, 1])
        v_slip, v_rolling, _ = samples["touching_signed"]
        samples["touching_contact"] = (v_slip, v_rolling, float(np.mean(material)))
    if slab.size:
        masses = frame.masses[slab]
        v_profile = float(np.average(vx[slab], weights=masses))
        samples["profile"] = _split(v_profile, -0.5 * float(np.average(omega[slab], weights=masses)) * diameter)
    return samples


def _standard_error(values):
    """Standard error of the mean of ``values`` over frames; NaN for one frame."""
    return float(np.std(values, ddof=1) / math.sqrt(values.size)) if values.size > 1 else math.nan


def _ratio(rolling, sliding):
    """Ratio of the means of per-frame ``rolling`` and ``sliding`` and its delta-method standard error."""
    mean_rolling, mean_sliding = float(np.mean(rolling)), float(np.mean(sliding))
    if mean_sliding == 0.0:
        return (math.copysign(math.inf, mean_rolling) if mean_rolling else math.nan), math.nan
    ratio = mean_rolling / mean_sliding
    return ratio, _standard_error(rolling - ratio * sliding) / abs(mean_sliding)


def rolling_readings(frames, *, band=1.0):
    """v_rolling, v_sliding and v_rolling / v_sliding at the base under each reading of `ROLLING_READINGS`.

    Each frame gives one value of v_slip, v_rolling and v_sliding per reading
    (module docstring for the grains and the sign convention); the results are
    their means over the frames in which the reading has grains. The ratio is
    the ratio of the means, not the mean of per-frame ratios, which a frame of
    v_sliding near zero would dominate; its standard error is the delta method's.

    Parameters
    ----------
    frames : sequence of Frame
        Snapshots of a steady flow on the base, wall 0, of normal +y at height
        ``wall_points[0, 1]``, with x the flow direction.
    band : float
        Height of the first slab above the base, in mass-weighted mean diameters, > 0; default 1.

    Returns
    -------
    dict
        Key of `ROLLING_READINGS` -> dict of ``v_slip``, ``v_rolling``, ``v_sliding`` [m/s] and ``ratio``
        (v_rolling / v_sliding, +-inf when the mean v_sliding is exactly 0, NaN for 0 / 0), each with its
        standard error over frames under the key suffixed ``_se`` (NaN for one frame or an infinite ratio),
        and ``n_frames``, the number of frames averaged. Frames 0.1 s apart are correlated, so the
        standard errors are lower bounds.

    Raises
    ------
    ValueError
        ``frames`` empty, ``band`` not a finite number > 0, wall 0 not of normal +y, or a reading
        with no grains in any frame.
    """
    frames = list(frames)
    if not frames:
        raise ValueError("rolling_readings: frames is empty; give at least one Frame")
    if not (math.isfinite(band) and band > 0):
        raise ValueError(f"rolling_readings: band must be a finite number > 0 (mean diameters), got {band!r}")
    per_frame = [_frame_samples(frame, band) for frame in frames]
    results = {}
    for key in ROLLING_READINGS:
        samples = np.array([samples[key] for samples in per_frame if key in samples]).reshape(-1, 3)
        if samples.shape[0] == 0:
            raise ValueError(f"rolling_readings: reading {key!r} has no grains in any of the {len(frames)} frames")
        ratio, ratio_se = _ratio(samples[:, 1], samples[:, 2])
        results[key] = {"n_frames": samples.shape[0], "ratio": ratio, "ratio_se": ratio_se}
        for column, name in enumerate(("v_slip", "v_rolling", "v_sliding")):
            results[key][name] = float(np.mean(samples[:, column]))
            results[key][f"{name}_se"] = _standard_error(samples[:, column])
    return results


def run_readings(path):
    """`rolling_readings` of a run file's averaging window (its last ``run.averaging_window`` of
    snapshots), with the run's shape, elliptic factor and mu_pw.

    Parameters
    ----------
    path : path
        A complete run file (:func:`granular_slip.io.runfile.load_run`).

    Returns
    -------
    dict
    """
    run = load_run(path)
    config = run.config
    end = run.frames[-1].time
    window = [frame for frame in run.frames if frame.time >= end - config.run.averaging_window - 1e-9]
    return {"shape": config.particles.shape, "elliptic_factor": config.particles.elliptic_factor,
            "mu_pw": config.base.friction, "n_frames": len(window), "readings": rolling_readings(window)}


def main(argv=None):
    """``python -m granular_slip.analysis.rolling_readings PRESET...``: the readings of every complete
    run file of ``data/runs/<PRESET>/`` in ``data/processed/<PRESET>/rolling_readings.json``."""
    presets = sys.argv[1:] if argv is None else argv
    if not presets:
        raise SystemExit("usage: python -m granular_slip.analysis.rolling_readings PRESET...")
    for preset in presets:
        paths = sorted(p for p in (Path("data") / "runs" / preset).glob("*.h5")
                       if not p.with_name(p.name + ".checkpoint").exists())
        table = {path.stem: run_readings(path) for path in paths}
        with atomic_write(Path("data") / "processed" / preset / "rolling_readings.json") as temporary:
            temporary.write_text(json.dumps(table, indent=1) + "\n")
        print(f"{preset}: {len(table)} runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The run configuration of a chute, and its TOML form.

A configuration has five sections, one frozen dataclass each, held by
`RunConfig`::

    [particles]  Particles       grain shape, size distribution, grain-grain contact law
    [base]       Base            grain-base contact law
    [chute]      Chute           inclination, bed height, periodic length, gravity
    [solver]     SolverSection  time step and Gauss-Seidel settings
    [run]        RunSettings     durations and output cadence

Values are SI (m, kg/m^3, s, m/s^2); lengths of the chute are in units of the
mean diameter ``particles.diameter``; angles are in degrees only in keys ending
in ``_deg``. Every section is validated on construction, and every error is a
`ConfigError` whose one-line message names the full key and its allowed range.
Only ``[run]`` is required in TOML: its keys ``duration``, ``averaging_window``,
``sampling_interval`` and ``snapshot_interval`` have no default.

A configuration is also refused when its run's summary could not be made, a bed thinner
than the second slab of the wall shear-rate band (`granular_slip.sampling.band_floor`), and
when its run would not fit: a bed of more than `MAX_GRAINS` grains, or a run whose memory
(`estimate_run`) exceeds `MEMORY_SHARE` of this machine's memory (`machine_memory`).
"""
import functools
import hashlib
import math
import numbers
import os
import tomllib
from dataclasses import MISSING, asdict, dataclass, field, fields
from pathlib import Path
from typing import ClassVar

import tomli_w

from granular_slip.chute import DEPOSIT_SOLID_FRACTION, MAX_SETTLE_FACTOR, bed_grains
from granular_slip.sampling import SHEAR_RATE_BAND, band_floor

#: Default scaled time step dt sqrt(g / d_p), used when neither solver.dt nor solver.dt_scaled is given.
DEFAULT_DT_SCALED = 0.01


class ConfigError(ValueError):
    """An invalid configuration; the message names the key and its allowed range."""


@dataclass(frozen=True)
class _Rule:
    """What values one key accepts."""

    kind: str  # "number", "integer" or "choice"
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[str, ...] = ()
    optional: bool = False

    def allowed(self):
        """The allowed values, as read after "must be"."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(choice) for choice in self.choices)
        bounds = ((">=", self.ge), (">", self.gt), ("<=", self.le), ("<", self.lt))
        return " and ".join(f"{op} {bound:g}" for op, bound in bounds if bound is not None)

    def check(self, key, value):
        """Return ``value`` normalised (numbers to float, integers to int), or raise."""
        if value is None and self.optional:
            return None
        if self.kind == "choice":
            if value not in self.choices:
                raise ConfigError(f"{key} = {value!r} is not allowed: must be {self.allowed()}")
            return value
        integer = self.kind == "integer"
        expected = numbers.Integral if integer else numbers.Real
        if isinstance(value, bool) or not isinstance(value, expected):
            noun = "an integer" if integer else "a number"
            raise ConfigError(f"{key} = {value!r} is not {noun}: must be {noun} {self.allowed()}")
        number = int(value) if integer else float(value)
        in_range = (
            math.isfinite(number)
            and (self.ge is None or number >= self.ge)
            and (self.gt is None or number > self.gt)
            and (self.le is None or number <= self.le)
            and (self.lt is None or number < self.lt)
        )
        if not in_range:
            raise ConfigError(f"{key} = {value!r} is out of range: must be {self.allowed()}")
        return number


def _number(default=MISSING, **bounds):
    return field(default=default, metadata={"rule": _Rule("number", **bounds)})


def _integer(default=MISSING, **bounds):
    return field(default=default, metadata={"rule": _Rule("integer", **bounds)})


def _choice(default, *choices, optional=False):
    return field(default=default, metadata={"rule": _Rule("choice", choices=choices, optional=optional)})


class _Section:
    """Validates every field of a section dataclass against its rule."""

    section: ClassVar[str]

    def __post_init__(self):
        for item in fields(self):
            key = f"{self.section}.{item.name}"
            value = item.metadata["rule"].check(key, getattr(self, item.name))
            object.__setattr__(self, item.name, value)

    def _fail(self, name, allowed):
        value = getattr(self, name)
        raise ConfigError(f"{self.section}.{name} = {value!r} is out of range: must be {allowed}")


@dataclass(frozen=True, kw_only=True)
class Particles(_Section):
    """The grains: shape, size distribution, density and grain-grain contact law.

    Attributes
    ----------
    shape : {"regular", "elongated"}
        Regular polygons, or regular polygons whose vertices lie on an ellipse.
    elliptic_factor : float
        Ratio ra/rb of the semi-axes of that ellipse [1]: 1 for "regular", > 1 for
        "elongated".
    n_vertices : int
        Vertices per polygon, >= 3.
    diameter : float
        Mean area-equivalent diameter d_p = sqrt(4 A / pi) [m], > 0.
    polydispersity : float
        p in [0, 0.5): diameters are uniform in d_p (1 - p) .. d_p (1 + p) [1].
    density : float
        Grain density rho_p [kg/m^3], > 0.
    friction : float
        Grain-grain Coulomb coefficient mu_p [1], >= 0.
    restitution : float
        Grain-grain normal restitution e_p [1], in [0, 1].
    vertex_axis : {"minor", "major"} or None
        The ellipse axis vertex 0 of an elongated grain lies on
        (:func:`granular_slip.geometry.elliptic_polygon`): "minor", or "major" as LMGC90's
        ``rigidOvoidPolygon`` places it; for pentagons these are two different shapes. None
        (the default): "minor". Only for shape "elongated".
    vertex_phase : {"random"} or None
        "random": the grains are irregular, each its own polygon, vertex 0 of each at a
        parametric angle phi0 on its ellipse drawn uniform in [0, 2 pi / n_vertices)
        (:func:`granular_slip.geometry.elliptic_polygon`'s ``phase``) in place of
        ``vertex_axis``, which must then be absent. None (the default): every grain's vertex 0
        on ``vertex_axis``. Only for shape "elongated".
    elliptic_factor_spread : float or None
        s in (0, 1): each grain's elliptic factor is uniform in elliptic_factor (1 - s) ..
        elliptic_factor (1 + s) [1], whose lower end must be >= 1, i.e.
        s <= 1 - 1 / elliptic_factor. None (the default): every grain's factor is
        ``elliptic_factor``. Only for shape "elongated".

    Whatever its phase and factor, grain p keeps its area-equivalent diameter
    d_p = sqrt(4 A_p / pi), drawn uniform within d_p (1 ± p) as ``polydispersity`` says.
    """

    section: ClassVar[str] = "particles"
    shape: str = _choice("regular", "regular", "elongated")
    elliptic_factor: float = _number(1.0, ge=1)
    n_vertices: int = _integer(5, ge=3)
    diameter: float = _number(1e-3, gt=0)
    polydispersity: float = _number(0.1, ge=0, lt=0.5)
    density: float = _number(1000.0, gt=0)
    friction: float = _number(0.3, ge=0)
    restitution: float = _number(0.0, ge=0, le=1)
    vertex_axis: str | None = _choice(None, "minor", "major", optional=True)
    vertex_phase: str | None = _choice(None, "random", optional=True)
    elliptic_factor_spread: float | None = _number(None, gt=0, lt=1, optional=True)

    def __post_init__(self):
        super().__post_init__()
        if self.shape == "regular" and self.vertex_axis is not None:
            self._fail("vertex_axis", "absent for shape 'regular' (a regular polygon has one shape)")
        if self.shape == "regular" and self.elliptic_factor != 1:
            self._fail("elliptic_factor", "1 for shape 'regular'")
        if self.shape == "elongated" and self.elliptic_factor == 1:
            self._fail("elliptic_factor", "> 1 for shape 'elongated'")
        self._check_irregular()

    def _check_irregular(self):
        """Refuse a vertex phase or a factor spread that a grain of this shape cannot take."""
        if self.vertex_phase is not None and self.shape == "regular":
            self._fail("vertex_phase", "absent for shape 'regular' (a regular polygon has one shape)")
        if self.vertex_phase is not None and self.vertex_axis is not None:
            self._fail("vertex_phase", f"absent when particles.vertex_axis = {self.vertex_axis!r} is set "
                                       "(a random phase places vertex 0 in place of the axis)")
        if self.elliptic_factor_spread is None:
            return
        if self.shape == "regular":
            self._fail("elliptic_factor_spread", "absent for shape 'regular' (its elliptic factor is 1)")
        if self.elliptic_factor * (1 - self.elliptic_factor_spread) < 1:
            # rounded down, so that the value the message names is itself accepted
            largest = math.floor((1 - 1 / self.elliptic_factor) * 1e6) / 1e6
            self._fail("elliptic_factor_spread",
                       f"<= {largest:g} (1 - 1 / particles.elliptic_factor, with particles.elliptic_factor = "
                       f"{self.elliptic_factor:g}) so that every grain's factor is >= 1")


@dataclass(frozen=True, kw_only=True)
class Base(_Section):
    """The grain-base contact law.

    Attributes
    ----------
    friction : float
        Grain-base Coulomb coefficient mu_pw [1], >= 0.
    restitution : float
        Grain-base normal restitution e_pw [1], in [0, 1].
    """

    section: ClassVar[str] = "base"
    friction: float = _number(0.8, ge=0)
    restitution: float = _number(0.0, ge=0, le=1)


@dataclass(frozen=True, kw_only=True)
class Chute(_Section):
    """The inclined chute: a flat base, periodic along the flow.

    Attributes
    ----------
    angle_deg : float
        Inclination theta [degrees], in [0, 90).
    height : float
        Bed height H / d_p [1], at least the height of the second slab of the wall shear-rate band
        (:func:`granular_slip.sampling.band_floor` of ``run.slab_width``: 2 for slabs of 1 d_p),
        below which the run's wall shear rate has fewer than two slabs to fit.
    length : float
        Periodic length / d_p [1], >= 5.
    gravity : float
        Gravitational acceleration g [m/s^2], > 0.
    launch_angle_deg : float or None
        Inclination of the first ``launch_duration`` seconds after the tilt [degrees], in
        [0, 90), after which the chute is set to ``angle_deg``: a bed set flowing on a steeper
        chute, then observed on this one (the stopping protocol of h_stop). None (the default):
        the chute is at ``angle_deg`` from the tilt on.
    launch_duration : float or None
        Duration of that launch [s], > 0; given together with ``launch_angle_deg``, at least
        one time step and at most ``run.duration - run.averaging_window`` (the window sees
        ``angle_deg``).
    """

    section: ClassVar[str] = "chute"
    angle_deg: float = _number(29.0, ge=0, lt=90)
    height: float = _number(30.0, gt=0)
    length: float = _number(40.0, ge=5)
    gravity: float = _number(9.81, gt=0)
    launch_angle_deg: float | None = _number(None, ge=0, lt=90, optional=True)
    launch_duration: float | None = _number(None, gt=0, optional=True)

    def __post_init__(self):
        super().__post_init__()
        if (self.launch_angle_deg is None) != (self.launch_duration is None):
            raise ConfigError("chute.launch_angle_deg and chute.launch_duration: give both or neither, got "
                              f"{self.launch_angle_deg!r} and {self.launch_duration!r}")

    @property
    def launched(self):
        """bool: The flow starts on a launch at ``launch_angle_deg``."""
        return self.launch_angle_deg is not None


@dataclass(frozen=True, kw_only=True)
class SolverSection(_Section):
    """Time step and nonlinear Gauss-Seidel settings.

    At most one of ``dt`` and ``dt_scaled`` is given; when neither is,
    ``dt_scaled`` is `DEFAULT_DT_SCALED`. `RunConfig.dt` gives the step in seconds.

    Attributes
    ----------
    dt : float or None
        Time step [s], > 0.
    dt_scaled : float or None
        Time step in units of sqrt(d_p / g) [1], > 0.
    theta : float
        Moreau-Jean theta-method parameter [1], in [0.5, 1].
    tolerance : float
        Relative convergence tolerance of Gauss-Seidel [1], in (0, 1).
    max_iterations : int
        Gauss-Seidel sweeps per step at most, >= 1.
    criterion : {"quad", "maxm", "qm16"}
        Convergence measure: quadratic mean or maximum of the relative impulse change, or
        LMGC90's 'QM/16' (the quadratic means below the tolerance and the maxima below
        16.666 times it).
    alert_scaled : float or None
        Alert distance of the contact detection in units of the smallest grain diameter [1],
        > 0; None (the default): :class:`granular_slip.Simulation`'s 0.02.
    max_displacement : float or None
        Runaway guard: the largest step of a body relative to the flow around it, in units of
        the smallest diameter [1], in (0, 1]; None (the default): :class:`granular_slip.Simulation`'s 0.5.
    contact_configuration : {"start", "predicted"} or None
        Where each step's contacts are detected: at its start, the gaps advanced by
        (1 - theta) dt u_n, or at q + (1 - theta) dt v, LMGC90's configuration; None (the
        default): "start".
    face_gap : {"clipped", "vertex"} or None
        The gap of a face-to-face contact point clipped to the reference face: the clipped
        point's, or its incident vertex's, LMGC90's shadow overlap (``Simulation``'s
        ``face_gap``); None (the default): "clipped".
    wall_contact_points : {"all", "two-lowest"} or None
        A grain's contact points at the base: every vertex within the alert distance, or the two
        lowest vertices on the base's side of the grain's centre, LMGC90's polygon-line contact
        (``Simulation``'s ``wall_contact_points``); None (the default): "all".
    start_at_tilt : {"warm", "cold"} or None
        The first solve of the flow: "warm" starts from the deposit's last contact impulses,
        "cold" from zero, as an engine restarted from the deposit's positions and velocities
        alone; None (the default): "warm". Below a tight tolerance the two flows differ.
    anderson_memory : int or None
        Anderson extrapolation of the Gauss-Seidel impulses over this many past differences,
        >= 0 (``SolverSettings.anderson_memory``); None (the default) or 0: plain Gauss-Seidel.
    anderson_period : int or None
        Sweeps between two extrapolations, >= 1; None (the default): 1.
    threads : int or None
        Threads of the Gauss-Seidel sweep, 1 or 2 (``SolverSettings.threads``: with 2, another
        sweep order, the same run on any machine, faster only with two free cores); None (the
        default): 1.
    """

    section: ClassVar[str] = "solver"
    dt: float | None = _number(None, gt=0, optional=True)
    dt_scaled: float | None = _number(None, gt=0, optional=True)
    theta: float = _number(0.5, ge=0.5, le=1)
    tolerance: float = _number(1e-4, gt=0, lt=1)
    max_iterations: int = _integer(20000, ge=1)
    criterion: str = _choice("quad", "quad", "maxm", "qm16")
    alert_scaled: float | None = _number(None, gt=0, optional=True)
    max_displacement: float | None = _number(None, gt=0, le=1, optional=True)
    contact_configuration: str | None = _choice(None, "start", "predicted", optional=True)
    face_gap: str | None = _choice(None, "clipped", "vertex", optional=True)
    wall_contact_points: str | None = _choice(None, "all", "two-lowest", optional=True)
    start_at_tilt: str | None = _choice(None, "warm", "cold", optional=True)
    anderson_memory: int | None = _integer(None, ge=0, optional=True)
    anderson_period: int | None = _integer(None, ge=1, optional=True)
    threads: int | None = _integer(None, ge=1, le=2, optional=True)

    def __post_init__(self):
        if self.dt is not None and self.dt_scaled is not None:
            raise ConfigError("solver.dt and solver.dt_scaled are both given: give at most one")
        if self.dt is None and self.dt_scaled is None:
            object.__setattr__(self, "dt_scaled", DEFAULT_DT_SCALED)
        super().__post_init__()


@dataclass(frozen=True, kw_only=True)
class RunSettings(_Section):
    """Durations, output cadence and seed of a run.

    Attributes
    ----------
    duration : float
        Flow time after tilting [s], > 0.
    settle_duration : float
        Deposition time before tilting [s], > 0.
    averaging_window : float
        Final part of the flow averaged for profiles [s], > 0 and <= duration.
    sampling_interval : float
        Time between samples of the series [s], > 0 and >= the time step.
    snapshot_interval : float
        Time between state snapshots written to the run file [s], > 0.
    checkpoint_interval : int
        Steps between checkpoints, >= 1.
    seed : int
        Seed of the random generator, >= 0.
    slab_width : float
        Width of the slabs of the profiles, in units of d_p [1], > 0, with at least two slab
        centres strictly inside the wall shear-rate band
        (:data:`granular_slip.sampling.SHEAR_RATE_BAND`): below 1.6, or between 2 and 8/3.
    contact_stress : {"every_step"} or None
        How the profiles' contact stress averages the window. None (the default, and what the
        paper campaign ran): the single-step contact forces of the window's sample frames, one
        step in ``sampling_interval / dt``. ``"every_step"``: the contact forces of every step of
        the window, each sampling interval's mean kept beside its frame; the kinematic profiles
        and wall quantities are unchanged, the stresses lose most of their sampling error for
        the cost of coarse-graining every step (``bench/RESULTS.md``).
    """

    section: ClassVar[str] = "run"
    duration: float = _number(gt=0)
    settle_duration: float = _number(0.5, gt=0)
    averaging_window: float = _number(gt=0)
    sampling_interval: float = _number(gt=0)
    snapshot_interval: float = _number(gt=0)
    checkpoint_interval: int = _integer(2000, ge=1)
    seed: int = _integer(0, ge=0)
    slab_width: float = _number(1.0, gt=0)
    contact_stress: str | None = _choice(None, "every_step", optional=True)

    def __post_init__(self):
        super().__post_init__()
        if self.averaging_window > self.duration:
            self._fail("averaging_window", f"> 0 and <= run.duration = {self.duration!r}")
        if band_floor(self.slab_width) is None:
            low, high = SHEAR_RATE_BAND
            self._fail("slab_width", f"> 0 with two slab centres (k + 1/2) run.slab_width strictly inside the "
                                     f"wall shear-rate band ({low:g} d, {high:g} d): below 1.6, or between 2 and 8/3")

    def times_scaled(self, factor):
        """The times of this section (every key in seconds) multiplied by ``factor``, as a dict.

        With ``factor = sqrt(g0 / g)`` a run at gravity g covers the same
        dimensionless time (in units of sqrt(d_p / g)) as one at g0.
        """
        if not (math.isfinite(factor) and factor > 0):
            raise ConfigError(f"times_scaled: factor must be a finite number > 0, got {factor!r}")
        return {name: factor * getattr(self, name) for name in TIME_KEYS}


#: The keys of [run] that are times in seconds.
TIME_KEYS = ("duration", "settle_duration", "averaging_window", "sampling_interval", "snapshot_interval")

#: Grains a run may hold at most. The engine needs 4.7 KiB per grain (`ENGINE_BYTES_PER_GRAIN`), so a
#: million grains take 4.5 GiB before any frame is kept, a fifth of the 24 GiB of the machine of
#: bench/RESULTS.md; and a step of them takes about 150 s there (150 us per body, flat from N = 10000
#: to 20000), a second of flow at dt sqrt(g / d_p) = 0.01 and d_p = 1 mm (9900 steps) 17 days.
MAX_GRAINS = 1_000_000
#: Share of this machine's memory (`machine_memory`) a run may need at most; the rest is left to the
#: system and to other work.
MEMORY_SHARE = 0.75
#: Bytes per grain in the engine: 1966 held and 2799 of per-step temporaries at their peak, on the
#: flowing bed of 5000 grains of bench/RESULTS.md.
ENGINE_BYTES_PER_GRAIN = 4800
#: Bytes per grain of a kept frame: the body state (positions, angles, velocities, omegas: 48 B) and
#: the contacts (bodies, points, normals, impulses, arms: 96 B each), at most 4 per grain (3.4-3.5 in
#: the flowing beds of bench/RESULTS.md, 2.6-2.8 in the 73 grains of the integration tests).
FRAME_BYTES_PER_GRAIN = 48 + 4 * 96
#: Bytes of a kept frame besides its grains: array headers and the Frame object (1.4 KiB measured).
FRAME_BYTES = 2048
#: Bytes a run keeps per step: the step's solver statistics (269 B measured).
STEP_BYTES = 300
#: Bytes a run keeps per sample: one value of each of the 11 series, as a Python float in a list.
SAMPLE_BYTES = 11 * 32


@functools.cache
def machine_memory():
    """The memory this process may use [bytes]: the physical memory, or its cgroup's limit if lower."""
    memory = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(limit).read_text().strip()
        except OSError:
            continue
        if text.isdigit():  # cgroup v2 writes "max" when unlimited
            memory = min(memory, int(text))
    return memory


@dataclass(frozen=True)
class RunEstimate:
    """What a run needs at most, from its configuration alone (see `estimate_run`).

    Attributes
    ----------
    grains : float
        Grains of the bed, ``max(1, granular_slip.chute.bed_grains(H, L))``.
    frames : float
        Frames kept: a snapshot every ``run.snapshot_interval`` and the tilt, and every sample
        of the averaging window.
    steps : float
        Time steps: the flow and a deposit of up to ``MAX_SETTLE_FACTOR`` times ``run.settle_duration``.
    engine_bytes : float
        The engine: ``ENGINE_BYTES_PER_GRAIN`` per grain.
    frame_bytes : float
        The frames, each held twice: in the run's list, and in the run file read back (at the end
        by ``granular-slip run``, on resuming by the run).
    record_bytes : float
        The per-step solver statistics and the series.
    """

    grains: float
    frames: float
    steps: float
    engine_bytes: float
    frame_bytes: float
    record_bytes: float

    @property
    def total_bytes(self):
        """float: The memory of the run [bytes]."""
        return self.engine_bytes + self.frame_bytes + self.record_bytes


def estimate_run(config, grains=None, dt=None):
    """The grains, frames, steps and memory of a run of ``config`` (`RunEstimate`).

    The memory is a bound from measured sizes (`ENGINE_BYTES_PER_GRAIN`, `FRAME_BYTES_PER_GRAIN`,
    `FRAME_BYTES`, `STEP_BYTES`, `SAMPLE_BYTES`) of what grows with the configuration: the
    engine, the kept frames and the per-step records; not the interpreter and libraries (about
    200 MiB), nor the profiles' slabs. Counts are floats: inf where they overflow.

    Parameters
    ----------
    config : RunConfig
    grains : float, optional
        Estimate for this many grains instead of the bed's.
    dt : float, optional
        Estimate for this time step [s] instead of the configuration's.
    """
    chute, run, dt = config.chute, config.run, config.dt() if dt is None else dt
    if grains is None:
        grains = max(1.0, bed_grains(chute.height, chute.length))
    frames = run.duration / max(run.snapshot_interval, dt) + run.averaging_window / max(run.sampling_interval, dt) + 1
    steps = (MAX_SETTLE_FACTOR * run.settle_duration + run.duration) / dt
    samples = run.duration / max(run.sampling_interval, dt)
    return RunEstimate(grains=grains, frames=frames, steps=steps, engine_bytes=grains * ENGINE_BYTES_PER_GRAIN,
                       frame_bytes=2 * frames * (grains * FRAME_BYTES_PER_GRAIN + FRAME_BYTES),
                       record_bytes=steps * STEP_BYTES + samples * SAMPLE_BYTES)


def _bytes(count):
    """``count`` bytes in binary units, e.g. "36 TiB"."""
    if not math.isfinite(count):
        return f"{count} B"
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if count < 1024 or unit == "PiB":
            return f"{count:.2g} {unit}" if count < 100 else f"{count:.0f} {unit}"
        count /= 1024


def _keys_are(config, keys):
    """"a = 1 is" or "a = 1 and b = 2 are", for the full keys ``keys`` of ``config``."""
    named = [f"{key} = {getattr(getattr(config, key.split('.')[0]), key.split('.')[1])!r}" for key in keys]
    return named[0] + " is" if len(named) == 1 else " and ".join(named) + " are"


def _bed_keys(chute):
    """The key(s) of the bed's size the furthest above its default: chute.height, chute.length or both
    (both when each is above its default and within a factor 10 of the other's excess)."""
    defaults = {item.name: item.default for item in fields(Chute)}
    excess = {name: getattr(chute, name) / defaults[name] for name in ("height", "length")}
    top = max(excess.values())
    return [f"chute.{name}" for name, ratio in excess.items() if ratio == top or (ratio > 1 and ratio >= top / 10)]


def _check_resources(config):
    """Raise a ConfigError unless a run of ``config`` fits `MAX_GRAINS` and `MEMORY_SHARE` of
    `machine_memory`. The memory's message names the bed's keys when a bed of the default size
    would fit, else the keys that make the frames or the steps too many: the time step's when the
    default step would fit, else the duration's."""
    estimate = estimate_run(config)
    if estimate.grains > MAX_GRAINS:
        raise ConfigError(
            f"{_keys_are(config, _bed_keys(config.chute))} out of range: the chute would hold about "
            f"{estimate.grains:.1e} grains (≈ {_bytes(estimate.total_bytes)}), more than the {MAX_GRAINS:.0e} "
            f"grains a run may hold (chute.height x chute.length x {DEPOSIT_SOLID_FRACTION:.2f} / (pi / 4))")
    memory = machine_memory()
    limit = MEMORY_SHARE * memory
    if not estimate.total_bytes > limit:
        return
    defaults = {item.name: item.default for item in fields(Chute)}
    default_bed = estimate_run(config, bed_grains(defaults["height"], defaults["length"]))
    if default_bed.total_bytes <= limit:
        keys = _bed_keys(config.chute)
    elif default_bed.frame_bytes >= default_bed.record_bytes:
        run = config.run
        snapshots = run.duration / run.snapshot_interval >= run.averaging_window / run.sampling_interval
        keys = (["run.duration", "run.snapshot_interval"] if snapshots
                else ["run.averaging_window", "run.sampling_interval"])
    elif estimate_run(config, dt=DEFAULT_DT_SCALED * math.sqrt(config.particles.diameter / config.chute.gravity)
                      ).total_bytes <= limit:
        keys = ["solver.dt" if config.solver.dt is not None else "solver.dt_scaled"]
    else:
        run = config.run
        keys = ["run.duration" if run.duration >= MAX_SETTLE_FACTOR * run.settle_duration else "run.settle_duration"]
    raise ConfigError(
        f"{_keys_are(config, keys)} out of range: the run would need about {_bytes(estimate.total_bytes)} "
        f"({round(estimate.grains)} grains: {_bytes(estimate.engine_bytes)} in the engine, "
        f"{_bytes(estimate.frame_bytes)} for {estimate.frames:.3g} frames kept twice, "
        f"{_bytes(estimate.record_bytes)} for the records of {estimate.steps:.3g} steps), more than the "
        f"{_bytes(limit)} a run may use ({MEMORY_SHARE:.0%} of this machine's {_bytes(memory)})")


_SECTIONS = {"particles": Particles, "base": Base, "chute": Chute, "solver": SolverSection, "run": RunSettings}


@dataclass(frozen=True, kw_only=True)
class RunConfig:
    """The whole configuration of one chute run.

    Attributes
    ----------
    particles : Particles
    base : Base
    chute : Chute
    solver : SolverSection
    run : RunSettings
    """

    particles: Particles = field(default_factory=Particles)
    base: Base = field(default_factory=Base)
    chute: Chute = field(default_factory=Chute)
    solver: SolverSection = field(default_factory=SolverSection)
    run: RunSettings

    def __post_init__(self):
        if self.run.sampling_interval < self.dt():
            raise ConfigError(
                f"run.sampling_interval = {self.run.sampling_interval!r} is out of range: "
                f"must be > 0 and >= the time step {self.dt()!r} s"
            )
        observed = self.run.duration - self.run.averaging_window
        if self.chute.launched and not self.dt() <= self.chute.launch_duration <= observed:
            raise ConfigError(
                f"chute.launch_duration = {self.chute.launch_duration!r} is out of range: must be >= the time step "
                f"{self.dt()!r} s and <= run.duration - run.averaging_window = {observed!r} s (the window observes "
                "chute.angle_deg)"
            )
        floor = band_floor(self.run.slab_width)
        if self.chute.height < floor:
            low, high = SHEAR_RATE_BAND
            raise ConfigError(
                f"chute.height = {self.chute.height!r} is out of range: must be >= {floor:g} with run.slab_width = "
                f"{self.run.slab_width:g} (the bed must reach the second slab centred in the wall shear-rate band, "
                f"{low:g} d to {high:g} d above the base)"
            )
        _check_resources(self)

    def dt(self):
        """The time step [s]: ``solver.dt``, or ``solver.dt_scaled * sqrt(d_p / g)``."""
        if self.solver.dt is not None:
            return self.solver.dt
        return self.solver.dt_scaled * math.sqrt(self.particles.diameter / self.chute.gravity)

    def to_dict(self):
        """The configuration as ``{section: {key: value}}``, keys that are None left out."""
        return {
            name: {key: value for key, value in asdict(getattr(self, name)).items() if value is not None}
            for name in _SECTIONS
        }

    def to_toml(self):
        """The canonical TOML text of the configuration (every key, fixed order)."""
        return tomli_w.dumps(self.to_dict())

    def run_id(self):
        """First 12 hex digits of the SHA-256 of `to_toml` (which includes the seed)."""
        return hashlib.sha256(self.to_toml().encode()).hexdigest()[:12]

    @classmethod
    def from_dict(cls, data):
        """Build from ``{section: {key: value}}``, rejecting unknown sections and keys.

        Parameters
        ----------
        data : dict of str to dict
            As parsed from TOML; absent sections and keys take their defaults.

        Returns
        -------
        RunConfig

        Raises
        ------
        ConfigError
            On an unknown section or key, a missing required key or a bad value.
        """
        unknown = sorted(set(data) - set(_SECTIONS))
        if unknown:
            raise ConfigError(f"unknown section [{unknown[0]}]: sections are {', '.join(_SECTIONS)}")
        sections = {}
        for name, section_cls in _SECTIONS.items():
            values = data.get(name, {})
            if not isinstance(values, dict):
                raise ConfigError(f"{name} = {values!r} is not a table: must be a [{name}] section")
            keys = [item.name for item in fields(section_cls)]
            unknown = sorted(set(values) - set(keys))
            if unknown:
                raise ConfigError(f"unknown key {name}.{unknown[0]}: keys of [{name}] are {', '.join(keys)}")
            missing = [
                item.name
                for item in fields(section_cls)
                if item.default is MISSING and item.name not in values
            ]
            if missing:
                raise ConfigError(f"missing key {name}.{missing[0]}: it has no default")
            sections[name] = section_cls(**values)
        return cls(**sections)

    @classmethod
    def from_toml(cls, source):
        """Parse TOML text, or read a file.

        Parameters
        ----------
        source : str or os.PathLike
            A path (an ``os.PathLike``, or a one-line str ending in ``.toml``), or TOML text.

        Returns
        -------
        RunConfig

        Raises
        ------
        ConfigError
            On unreadable files, invalid TOML or invalid values.
        """
        if isinstance(source, os.PathLike) or ("\n" not in source and source.endswith(".toml")):
            return load_config(source)
        try:
            data = tomllib.loads(source)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"invalid TOML: {exc}") from None
        return cls.from_dict(data)


def load_config(path):
    """Read a TOML configuration file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    RunConfig

    Raises
    ------
    ConfigError
        Prefixed with the path: the file is unreadable, not TOML, or invalid.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the configuration: {exc.strerror}") from None
    try:
        return RunConfig.from_toml(text)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None

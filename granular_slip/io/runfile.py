"""One self-describing HDF5 file per run.

Every dataset has a ``units`` attribute ("1" when dimensionless); attributes
carry their units in this tree. Layout of schema version 1::

    /                        attrs: format = "granular_slip.run", schema_version, run_id
    /config                  attrs: toml (the configuration text, verbatim)
    /provenance              attrs: package_version, git_commit, seed, platform, python,
                                    numpy, created (ISO 8601, UTC), wall_time_s [s]
    /shapes                  the bodies, the same in every snapshot
        vertex_offsets       (n_bodies + 1,) int64        [1]
        local_vertices       (n_vertices, 2)              [m]
        masses               (n_bodies,)                  [kg/m]
        inertias             (n_bodies,)                  [kg m]
        diameters            (n_bodies,)                  [m]
    /walls                   attrs: periodic_length [m] (NaN when not periodic)
        points               (n_walls, 2)                 [m]
        normals              (n_walls, 2)                 [1]
    /series/<name>           (n_samples,), one of them "time" [s]; units given by the writer
    /snapshots/<index:06d>   attrs: time [s], dt [s]
        positions            (n_bodies, 2)                [m]
        angles               (n_bodies,)                  [rad]
        velocities           (n_bodies, 2)                [m/s]
        omegas               (n_bodies,)                  [rad/s]
        contact_bodies       (n_contacts, 2) int64        [1]
        contact_points       (n_contacts, 2)              [m]
        contact_normals      (n_contacts, 2)              [1]
        contact_impulses     (n_contacts, 2)              [N s/m]
        contact_arms         (n_contacts, 2, 2)           [m]
        contact_stress_sums  (n_slabs, 4)                 [N m/m] optional: the mean over the
                             snapshot's sampling interval of every step's contact stress sums,
                             slabs from the base (run.contact_stress = "every_step")
    /profiles/<name>         arrays of any shape, units given by the writer (optional group)
    /wall/<name>             0-d datasets, units given by the writer (optional group)

The array conventions are those of `granular_slip.frame.Frame`. Files are never
appended to: `write_run` rewrites the whole file atomically, so a reader never
sees a half-written run.
"""
import datetime
import platform
import subprocess
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from granular_slip.config import RunConfig
from granular_slip.frame import Frame
from granular_slip.io.atomic import atomic_write
from granular_slip.io.header import check_header

SCHEMA_VERSION = 1
FORMAT = "granular_slip.run"

_SHAPES = {
    "vertex_offsets": "1",
    "local_vertices": "m",
    "masses": "kg/m",
    "inertias": "kg m",
    "diameters": "m",
}
_WALLS = {"points": ("wall_points", "m"), "normals": ("wall_normals", "1")}
_SNAPSHOT = {
    "positions": "m",
    "angles": "rad",
    "velocities": "m/s",
    "omegas": "rad/s",
    "contact_bodies": "1",
    "contact_points": "m",
    "contact_normals": "1",
    "contact_impulses": "N s/m",
    "contact_arms": "m",
}
_SHARED = (*_SHAPES, "wall_points", "wall_normals")


class RunFileError(ValueError):
    """A run file that is missing, corrupt, foreign or too new; the message names the file."""


@dataclass(frozen=True, kw_only=True)
class RunHeader:
    """The identity of a run file, as returned by `read_run_header`.

    Attributes
    ----------
    path : pathlib.Path
    schema_version : int
    run_id : str
    config_toml : str
        The configuration text, verbatim.
    provenance : dict
        Package version, git commit, seed, platform, versions, creation time, wall time [s],
        and the run's status.
    """

    path: Path
    schema_version: int
    run_id: str
    config_toml: str
    provenance: dict

    @property
    def config(self):
        """The parsed configuration, a `RunConfig`."""
        return RunConfig.from_toml(self.config_toml)


@dataclass(frozen=True, kw_only=True)
class Run(RunHeader):
    """The content of a run file, as returned by `load_run`.

    The `RunHeader` fields (identity and configuration), and:

    Attributes
    ----------
    series : dict of str to ndarray of shape (n_samples,)
        Time series, among them "time" [s].
    frames : tuple of Frame
        The snapshots, in time order.
    profiles : dict of str to ndarray, or None
    wall : dict of str to scalar, or None
    contact_stress : tuple of (ndarray of shape (n_slabs, 4) or None)
        Beside each frame, the mean contact stress sums of its sampling interval, or None.
    units : dict of str to str
        Units of every series, profile and wall value, keyed "series/<name>",
        "profiles/<name>", "wall/<name>".
    """

    series: dict
    frames: tuple
    profiles: dict | None
    wall: dict | None
    contact_stress: tuple
    units: dict


def collect_provenance(*, seed, wall_time_s):
    """The provenance record of a run made now, by this interpreter and source tree.

    Parameters
    ----------
    seed : int
        Seed of the run.
    wall_time_s : float
        Wall-clock duration of the run [s].

    Returns
    -------
    dict
        package_version, git_commit ("unknown" outside a git repository), seed,
        platform, python, numpy, created (ISO 8601, UTC), wall_time_s.
    """
    from granular_slip import __version__  # at call time: granular_slip/__init__ may import this module

    return {
        "package_version": __version__,
        "git_commit": _git_commit(),
        "seed": seed,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "wall_time_s": wall_time_s,
    }


def _git_commit():
    try:
        result = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return result.stdout.strip() if result.returncode == 0 else "unknown"


def write_run(path, *, config_toml, run_id, provenance, frames, series, profiles=None, wall=None,
              contact_stress=None):
    """Write a whole run file atomically, replacing any previous one.

    Parameters
    ----------
    path : str or os.PathLike
    config_toml : str
        The configuration text, stored verbatim.
    run_id : str
    provenance : dict of str to str, int or float
        Usually from `collect_provenance`.
    frames : sequence of Frame
        At least one; all share shapes, walls and periodic length, stored once.
    series : dict of str to (ndarray of shape (n_samples,), str)
        Time series and their units; must contain "time".
    profiles : dict of str to (ndarray, str), optional
        Profiles and their units.
    wall : dict of str to (float, str), optional
        Scalars at the wall and their units.
    contact_stress : sequence of (ndarray of shape (n_slabs, 4) or None), optional
        One per frame: the mean contact stress sums of its sampling interval, or None.

    Raises
    ------
    ValueError
        If there is no frame, the frames differ in shapes or walls, the series
        lack "time" or differ in length, or contact_stress is not one per frame.
    """
    if not frames:
        raise ValueError("write_run needs at least one frame: it stores the shapes and walls")
    first = frames[0]
    for index, frame in enumerate(frames[1:], start=1):
        if frame.periodic_length != first.periodic_length or not all(
            np.array_equal(getattr(frame, name), getattr(first, name)) for name in _SHARED
        ):
            raise ValueError(f"frame {index} differs from frame 0 in shapes or walls, which are stored once")
    lengths = {name: np.shape(values) for name, (values, _) in series.items()}
    if "time" not in series or len(set(lengths.values())) != 1 or len(lengths["time"]) != 1:
        raise ValueError(f"series must be 1-D of one length and include 'time'; got shapes {lengths}")
    contact_stress = [None] * len(frames) if contact_stress is None else list(contact_stress)
    if len(contact_stress) != len(frames):
        raise ValueError(f"contact_stress must hold one entry per frame: {len(contact_stress)} for {len(frames)}")

    with atomic_write(path) as temporary, h5py.File(temporary, "w") as file:
        file.attrs.update({"format": FORMAT, "schema_version": SCHEMA_VERSION, "run_id": run_id})
        file.create_group("config").attrs["toml"] = config_toml
        file.create_group("provenance").attrs.update(provenance)
        shapes = file.create_group("shapes")
        for name, units in _SHAPES.items():
            _dataset(shapes, name, getattr(first, name), units)
        walls = file.create_group("walls")
        walls.attrs["periodic_length"] = np.nan if first.periodic_length is None else first.periodic_length
        for name, (attribute, units) in _WALLS.items():
            _dataset(walls, name, getattr(first, attribute), units)
        _named_datasets(file.create_group("series"), series)
        snapshots = file.create_group("snapshots")
        for index, frame in enumerate(frames):
            snapshot = snapshots.create_group(f"{index:06d}")
            snapshot.attrs.update({"time": frame.time, "dt": frame.dt})
            for name, units in _SNAPSHOT.items():
                _dataset(snapshot, name, getattr(frame, name), units)
            if contact_stress[index] is not None:
                _dataset(snapshot, "contact_stress_sums", contact_stress[index], "N m/m")
        if profiles is not None:
            _named_datasets(file.create_group("profiles"), profiles)
        if wall is not None:
            _named_datasets(file.create_group("wall"), wall)


def _dataset(group, name, data, units):
    group.create_dataset(name, data=data).attrs["units"] = units


def _named_datasets(group, named):
    for name, (data, units) in named.items():
        _dataset(group, name, data, units)


def load_run(path):
    """Read a run file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Run

    Raises
    ------
    RunFileError
        If the file is missing, truncated or corrupt, not a granular_slip run
        file, or of a schema version newer than `SCHEMA_VERSION`.
    """
    return _open(path, _read)


def read_run_header(path):
    """Read a run file's identity (run_id, configuration and provenance) without its snapshots,
    series or profiles: a few kilobytes of a file that may hold hundreds of megabytes.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    RunHeader

    Raises
    ------
    RunFileError
        As `load_run`.
    """
    return _open(path, lambda path, file: RunHeader(**_header_fields(path, file)))


def _open(path, reader):
    """``reader(path, file)`` of the checked, open run file at ``path``; RunFileError otherwise."""
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"{path}: no such run file")
    try:
        with h5py.File(path, "r") as file:
            check_header(path, file, expected_format=FORMAT, supported_version=SCHEMA_VERSION,
                         kind="run file", error=RunFileError)
            return reader(path, file)
    except RunFileError:
        raise
    except (OSError, KeyError, ValueError) as exc:
        reason = " ".join(str(exc).split())
        raise RunFileError(f"{path}: unreadable or corrupt run file ({reason})") from exc


def _header_fields(path, file):
    return dict(
        path=path,
        schema_version=int(file.attrs["schema_version"]),
        run_id=file.attrs["run_id"],
        config_toml=file["config"].attrs["toml"],
        provenance={key: _python(value) for key, value in file["provenance"].attrs.items()},
    )


def _read(path, file):
    shapes = {name: file["shapes"][name][...] for name in _SHAPES}
    walls = file["walls"]
    periodic_length = float(walls.attrs["periodic_length"])
    shared = dict(
        shapes,
        wall_points=walls["points"][...],
        wall_normals=walls["normals"][...],
        periodic_length=None if np.isnan(periodic_length) else periodic_length,
    )
    snapshots = [file["snapshots"][key] for key in sorted(file["snapshots"], key=int)]
    frames = tuple(
        Frame(
            time=float(snapshot.attrs["time"]),
            dt=float(snapshot.attrs["dt"]),
            **{name: snapshot[name][...] for name in _SNAPSHOT},
            **shared,
        )
        for snapshot in snapshots
    )
    contact_stress = tuple(snapshot["contact_stress_sums"][...] if "contact_stress_sums" in snapshot else None
                           for snapshot in snapshots)
    units = {}
    groups = {}
    for group in ("series", "profiles", "wall"):
        if group in file:
            groups[group] = {}
            for name, dataset in file[group].items():
                groups[group][name] = dataset[()] if dataset.ndim == 0 else dataset[...]
                units[f"{group}/{name}"] = dataset.attrs["units"]
    return Run(
        **_header_fields(path, file),
        series=groups["series"],
        frames=frames,
        profiles=groups.get("profiles"),
        wall={name: _python(value) for name, value in groups["wall"].items()} if "wall" in groups else None,
        contact_stress=contact_stress,
        units=units,
    )


def _python(value):
    return value.item() if isinstance(value, np.generic) else value

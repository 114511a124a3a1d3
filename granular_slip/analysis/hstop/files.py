"""The files of an h_stop measurement: ``hstop.csv`` (one row per angle) and ``trials.csv`` (one
row per trial), written atomically and merged under a lock so that campaigns at different angles
may write one directory side by side."""
import csv
import io
from pathlib import Path

from granular_slip.analysis.hstop.bisection import HStopPoint, Trial
from granular_slip.campaign import exclusive
from granular_slip.io.atomic import atomic_write

#: Columns of ``hstop.csv`` and of ``trials.csv``.
HSTOP_COLUMNS = ("angle_deg", "h_stop_low", "h_stop_high", "h_stop")
TRIAL_COLUMNS = ("angle_deg", "height", "verdict", "mean_velocity", "launch_velocity", "observed")


def merge_points(previous, points):
    """The h_stop points of a directory after a campaign at some angles.

    Parameters
    ----------
    previous : sequence of HStopPoint
        The points the directory held (:func:`read_hstop`).
    points : sequence of HStopPoint
        The points just measured.

    Returns
    -------
    list of HStopPoint
        ``previous`` in its order, each angle measured again replaced by its new point, then
        the new angles in the order of ``points``: a campaign at one angle keeps the others.
    """
    new = {p.angle_deg: p for p in points}
    kept = [new.pop(p.angle_deg, p) for p in previous]
    return kept + [p for p in points if p.angle_deg in new]


def merge_into(directory, points, *, lock):
    """Merge ``points`` into the files of ``directory`` (:func:`merge_points`), reading and writing
    them while holding ``lock``, since another campaign may write the same files.

    Parameters
    ----------
    directory : path
    points : sequence of HStopPoint
    lock : path
        The lock file (:func:`granular_slip.campaign.exclusive`), waited for.
    """
    with exclusive(lock, wait=True):
        write_hstop(directory, merge_points(read_hstop(directory), points))


def write_hstop(directory, points):
    """Write ``hstop.csv`` (one row per angle) and ``trials.csv`` (one row per trial), atomically.

    Parameters
    ----------
    directory : path
        Usually ``data/processed/hstop``.
    points : sequence of HStopPoint
    """
    directory = Path(directory)
    _write_csv(directory / "hstop.csv", HSTOP_COLUMNS,
               [(p.angle_deg, p.low, p.high, p.h_stop) for p in points])
    _write_csv(directory / "trials.csv", TRIAL_COLUMNS,
               [(t.angle_deg, t.height, t.verdict, t.mean_velocity, t.launch_velocity, t.observed)
                for p in points for t in p.trials])


def _write_csv(path, columns, rows):
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows([[repr(v) if isinstance(v, float) else v for v in row] for row in rows])
    with atomic_write(path) as temporary:
        Path(temporary).write_text(buffer.getvalue())


def read_hstop(directory):
    """Read ``hstop.csv`` and ``trials.csv`` back.

    Parameters
    ----------
    directory : path

    Returns
    -------
    list of HStopPoint
        With their trials, in file order; [] if ``hstop.csv`` is absent.

    Raises
    ------
    ValueError
        A ``trials.csv`` without the columns of :data:`TRIAL_COLUMNS` (written before the
        three verdicts: ``granular-slip hstop`` writes it anew, reusing its run files).
    """
    directory = Path(directory)
    if not (directory / "hstop.csv").exists():
        return []
    with (directory / "hstop.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    trials = {}
    if (directory / "trials.csv").exists():
        with (directory / "trials.csv").open(newline="") as handle:
            reader = csv.DictReader(handle)
            missing = sorted(set(TRIAL_COLUMNS) - set(reader.fieldnames or ()))
            if missing:
                raise ValueError(f"{directory / 'trials.csv'}: no column {', '.join(missing)}; written by an older "
                                 "version: rerun `granular-slip hstop` on its angles, which reuses the run files")
            for row in reader:
                trial = Trial(float(row["angle_deg"]), float(row["height"]), row["verdict"],
                              *(float(row[key]) for key in ("mean_velocity", "launch_velocity", "observed")))
                trials.setdefault(trial.angle_deg, []).append(trial)
    return [HStopPoint(float(row["angle_deg"]), float(row["h_stop_low"]), float(row["h_stop_high"]),
                       tuple(trials.get(float(row["angle_deg"]), ()))) for row in rows]

"""Move a campaign preset's unfinished runs between clones or machines through git.

Run files are not committed: a clone holds only what is, and an unfinished run resumes from its
run file and its checkpoint (:mod:`granular_slip.chute_run`), tens of megabytes after a few
seconds of flow. :func:`pack` writes a slim copy (:mod:`granular_slip.slim`) of each unfinished
run of a directory, small enough to commit: its checkpoint and the frames its results read (the
tilt and the averaging windows), no snapshot of the flow between. :func:`unpack` puts the copies
back where no run is under way. Resumed from a packed copy, a run continues bit for bit: it ends
with the same series, profiles and wall values as if it had never been packed, and its run file
lacks the snapshots left out (their number is kept as ``carried_frames_dropped`` in its
provenance)::

    granular-slip carry pack paper      # data/runs/paper/ -> data/carry/paper/ (commit these)
    granular-slip carry unpack paper    # data/carry/paper/ -> data/runs/paper/, then resume
"""
import shutil
from pathlib import Path

from granular_slip.campaign import exclusive
from granular_slip.chute_run import checkpoint_path, end_state_path
from granular_slip.io.atomic import atomic_write
from granular_slip.io.checkpoint import load_checkpoint, save_checkpoint
from granular_slip.io.runfile import RunFileError, read_run_header
from granular_slip.slim import slim_copy

SUFFIX = ".h5.checkpoint"


def pack(run_dir, carry_dir):
    """Write a slim copy (:func:`granular_slip.slim.slim_copy`) of every unfinished run of
    ``run_dir`` into ``carry_dir``.

    Parameters
    ----------
    run_dir, carry_dir : path
        E.g. ``data/runs/paper`` and ``data/carry/paper``. A run is unfinished when it has a
        checkpoint (``NAME.h5.checkpoint``). The copy of a run that has finished in ``run_dir``
        (its end state or complete run file is there) is removed from ``carry_dir``; a copy of a
        run that ``run_dir`` knows nothing of (not unpacked yet) is kept.

    Returns
    -------
    dict of str to (int, int)
        For each run packed, the frames kept and the snapshots its copy lacks.
    """
    run_dir, carry_dir = Path(run_dir), Path(carry_dir)
    packed = {}
    for saved in sorted(run_dir.glob(f"*{SUFFIX}")):
        name = saved.name[: -len(SUFFIX)]
        packed[name] = _pack_one(saved, run_dir / f"{name}.h5", carry_dir)
    for stale in carry_dir.glob(f"*{SUFFIX}"):
        name = stale.name[: -len(SUFFIX)]
        finished = end_state_path(run_dir / f"{name}.h5").exists() or _complete(run_dir / f"{name}.h5")
        if name not in packed and finished:
            for path in _files(carry_dir / f"{name}.h5"):
                path.unlink(missing_ok=True)
    return packed


def _pack_one(saved, run_path, carry_dir):
    """Pack the run at ``run_path`` from its checkpoint ``saved``; returns (kept, dropped)."""
    carry_dir.mkdir(parents=True, exist_ok=True)
    target = carry_dir / run_path.name
    state = load_checkpoint(saved)
    if state["n_frames"] == 0:  # still depositing: the checkpoint is the whole run
        for path in _files(target):
            path.unlink(missing_ok=True)
        save_checkpoint(checkpoint_path(target), state)
        return 0, 0
    copy = slim_copy(run_path, target, force=True)
    return copy.frames_kept, copy.frames_dropped


def unpack(carry_dir, run_dir):
    """Put the packed runs of ``carry_dir`` back into ``run_dir`` where no run is under way.

    A packed run is left out when ``run_dir`` already holds a checkpoint, an end state or a
    complete run file of that name, or when a campaign process is running it (its lock is held).

    Parameters
    ----------
    carry_dir, run_dir : path

    Returns
    -------
    dict of str to str
        For each packed run, "unpacked" or why it was left out.
    """
    carry_dir, run_dir = Path(carry_dir), Path(run_dir)
    outcome = {}
    for saved in sorted(carry_dir.glob(f"*{SUFFIX}")):
        name = saved.name[: -len(SUFFIX)]
        run_path = run_dir / f"{name}.h5"
        run_dir.mkdir(parents=True, exist_ok=True)
        with exclusive(f"{run_path}.lock", wait=False) as acquired:
            if not acquired:
                outcome[name] = "left out: a campaign process is running it"
            elif checkpoint_path(run_path).exists() or end_state_path(run_path).exists() or _complete(run_path):
                outcome[name] = "left out: this data directory has its own state of it"
            else:
                for packed, path in zip(_files(carry_dir / f"{name}.h5"), _files(run_path)):
                    if packed.exists():  # the checkpoint last: without its run file it never appears
                        _copy(packed, path)
                outcome[name] = "unpacked"
    return outcome


def _files(run_path):
    """A run file, its end state and its checkpoint."""
    return [run_path, end_state_path(run_path), checkpoint_path(run_path)]


def _complete(run_path):
    try:
        return read_run_header(run_path).provenance.get("status") == "complete"
    except (OSError, RunFileError):
        return False


def _copy(source, target):
    with atomic_write(target) as temporary:
        shutil.copyfile(source, temporary)

"""Carry unfinished runs to another clone of the repository in a few megabytes, and back.

A run resumes from its checkpoint and its run file (:mod:`granular_slip.chute_run`). The run file
holds every snapshot so far: at the paper campaign's 0.1 s between snapshots and ~0.7 MB per
snapshot of 2000 grains, tens of megabytes after a few seconds of flow, too much to commit, and a
clone that holds only what is committed lacks the run. A run's results read two kinds of
frames only: the first (the tilt, where the flow's time starts) and those of its averaging window.

:func:`pack` copies each unfinished run of a directory (each one with a checkpoint) with only
these frames, and its checkpoint counting them; :func:`unpack` puts the copies back where no run
is under way. Resumed from a packed copy, a run continues bit for bit: it ends with the same
series, profiles and wall values as if it had never been packed, and its run file lacks the
snapshots dropped (their number is kept as ``carried_frames_dropped`` in its provenance)::

    granular-slip carry pack paper      # data/runs/paper/ -> data/carry/paper/ (commit these)
    granular-slip carry unpack paper    # data/carry/paper/ -> data/runs/paper/, then resume
"""
import shutil
from pathlib import Path

from granular_slip.campaign import exclusive
from granular_slip.chute_run import checkpoint_path, end_state_path
from granular_slip.config import RunConfig
from granular_slip.io.atomic import atomic_write
from granular_slip.io.checkpoint import load_checkpoint, save_checkpoint
from granular_slip.io.runfile import RunFileError, load_run, read_run_header, write_run
from granular_slip.run_recording import window_indices

SUFFIX = ".h5.checkpoint"


def pack(run_dir, carry_dir):
    """Copy every unfinished run of ``run_dir`` into ``carry_dir``, keeping only the frames its
    results read.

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
        For each run packed, the frames kept and dropped.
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
            stale.unlink()
            (carry_dir / f"{name}.h5").unlink(missing_ok=True)
    return packed


def _pack_one(saved, run_path, carry_dir):
    """Pack the run at ``run_path`` from its checkpoint ``saved``; returns (kept, dropped)."""
    state = load_checkpoint(saved)  # before the run file, which a later checkpoint only lengthens
    n_frames = int(state["n_frames"])
    carry_dir.mkdir(parents=True, exist_ok=True)
    target = carry_dir / run_path.name
    if n_frames == 0:  # still depositing: the checkpoint is the whole run
        target.unlink(missing_ok=True)
        save_checkpoint(checkpoint_path(target), state)
        return 0, 0
    run = load_run(run_path)
    frames, stress = run.frames[:n_frames], run.contact_stress[:n_frames]
    config = RunConfig.from_toml(state["config_toml"])
    kept = sorted({0, *window_indices(frames, frames[0].time, config)})
    dropped = n_frames - len(kept) + int(state.get("frames_dropped", 0))
    write_run(target, config_toml=run.config_toml, run_id=run.run_id,
              provenance={**run.provenance, "carried_frames_dropped": dropped},
              frames=[frames[k] for k in kept],
              series={name: (state[f"series_{name}"], run.units[f"series/{name}"]) for name in run.series},
              contact_stress=[stress[k] for k in kept])
    save_checkpoint(checkpoint_path(target), {**state, "n_frames": len(kept), "frames_dropped": dropped})
    return len(kept), dropped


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
                if (carry_dir / f"{name}.h5").exists():
                    _copy(carry_dir / f"{name}.h5", run_path)
                _copy(saved, checkpoint_path(run_path))  # last: a checkpoint without its run file never appears
                outcome[name] = "unpacked"
    return outcome


def _complete(run_path):
    try:
        return read_run_header(run_path).provenance.get("status") == "complete"
    except (OSError, RunFileError):
        return False


def _copy(source, target):
    with atomic_write(target) as temporary:
        shutil.copyfile(source, temporary)

"""A slim copy of a run file: only the frames its results read, still resumable.

A run file holds a snapshot every ``run.snapshot_interval`` of its flow besides the frames its
results are computed from: the tilt's (where the flow's time starts) and the samples of its
averaging window, with those of the windows of the shorter runs a lengthened run continues.
:func:`slim_copy` writes a copy with these frames only, and beside it the run's checkpoint
(``RUN.h5.checkpoint``) or end state (``RUN.h5.end_state``) counting them. From the copy a run
resumes or lengthens bit for bit (``granular-slip run CONFIG -o SMALL.h5 --resume``: the same
series, profiles and wall values as from the original), ``granular-slip summary`` and
``granular-slip windows`` print what they print of the original (the snapshot count of
``summary --json`` aside), and the provenance counts the snapshots left out
(``carried_frames_dropped``). What reads the snapshots between the tilt and the window
(``granular-slip vtk``, ``granular-slip attribution --transient``) finds fewer of them::

    granular-slip run data/configs/base_case.toml -o base.h5
    granular-slip slim base.h5 -o base_small.h5          # base_small.h5 and base_small.h5.end_state

:mod:`granular_slip.carry` moves a campaign's unfinished runs between clones as such copies.
"""
import errno
import os
from dataclasses import dataclass
from pathlib import Path

from granular_slip.chute_run import checkpoint_path, end_state_path
from granular_slip.config import RunConfig
from granular_slip.io.atomic import check_writable
from granular_slip.io.checkpoint import load_checkpoint, save_checkpoint
from granular_slip.io.runfile import load_run, read_run_header, write_run
from granular_slip.run_recording import step_counts, window_indices


@dataclass(frozen=True, kw_only=True)
class SlimCopy:
    """What :func:`slim_copy` wrote.

    Attributes
    ----------
    path : pathlib.Path
        The slim run file.
    states : tuple of pathlib.Path
        The end state and checkpoint written beside it, in that order (none, one or both).
    frames_kept : int
        Frames of the copy.
    frames_left_out : int
        Frames of the original the copy lacks.
    frames_dropped : int
        Snapshots the run lacks in all, those of earlier slim copies included (its provenance's
        ``carried_frames_dropped``).
    """

    path: Path
    states: tuple
    frames_kept: int
    frames_left_out: int
    frames_dropped: int


def kept_frames(frames, config):
    """Indices of the frames a run's results read.

    These are the tilt's (the first frame), the samples of the final averaging window of
    ``config`` (:func:`~granular_slip.run_recording.window_indices`, also a window only begun) and
    every sample frame one sampling interval from another: the windows of the shorter runs that a
    lengthened run continues, which ``granular-slip windows`` reads. A snapshot that falls on a
    sample next to a window is kept with it.

    Parameters
    ----------
    frames : sequence of Frame
        A run's frames, the first at the tilt.
    config : RunConfig
        The configuration the run continues with.

    Returns
    -------
    list of int
        Increasing.
    """
    if not frames:
        return []
    dt, every = config.dt(), step_counts(config)["sample_every"]
    tilt_time = frames[0].time
    steps = [round((frame.time - tilt_time) / dt) for frame in frames]
    samples = {step for step in steps if step % every == 0}
    in_spans = {k for k, step in enumerate(steps)
                if step in samples and (step - every in samples or step + every in samples)}
    return sorted({0, *window_indices(frames, tilt_time, config), *in_spans})


def slim_copy(source, target, *, force=False):
    """Copy the run file ``source`` to ``target`` with only the frames its results read
    (:func:`kept_frames`), and its checkpoint or end state beside it.

    The saved states are read before the run file (a later checkpoint only lengthens the run
    file), so that a run under way is copied as it stands at its checkpoint: the copy holds the
    frames and series of the checkpoint, status "running". When a checkpoint and an end state are
    both there (a complete run being lengthened), both are copied; an end state newer than the
    checkpoint (a run finishing as it is copied) is left out. Each state copied counts the frames
    kept of its own.

    Parameters
    ----------
    source : path
        A run file, with ``source.checkpoint`` or ``source.end_state`` beside it or neither.
    target : path
        The slim run file; its states are ``target.checkpoint`` and ``target.end_state``.
    force : bool
        Replace ``target`` and its states if they exist (those the copy has none of are removed).

    Returns
    -------
    SlimCopy

    Raises
    ------
    ValueError
        If ``target`` or one of its states is ``source`` or one of its states; if the run has no
        frame yet (still depositing: its checkpoint is the whole run) or its run file holds fewer
        frames than its checkpoint.
    granular_slip.io.runfile.RunFileError
        If ``source`` is not a readable run file.
    FileExistsError
        If ``target`` or one of its states exists and ``force`` is False (``filename`` names it).
    OSError
        If no file can be created beside ``target``.
    """
    source, target = Path(source), Path(target)
    if any(_same_file(mine, theirs) for mine in _with_states(source) for theirs in _with_states(target)):
        raise ValueError(f"{target}: is the input {source} or a file beside it (its checkpoint or end "
                         "state): write the slim copy elsewhere")
    read_run_header(source)
    existing = [path for path in _with_states(target) if path.exists()]
    if existing and not force:
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(existing[0]))
    check_writable(target)

    saved = {path: load_checkpoint(path) for path in _with_states(source)[1:] if path.exists()}
    run = load_run(source)
    resume = next(iter(saved.values()), None)  # the checkpoint before the end state, as a resumed run
    n_frames = len(run.frames) if resume is None else int(resume["n_frames"])
    if n_frames == 0:
        raise ValueError(f"{source}: the run is still depositing: its checkpoint "
                         f"{checkpoint_path(source)} is all of it")
    if n_frames > len(run.frames):
        raise ValueError(f"{source}: holds {len(run.frames)} frames, fewer than the {n_frames} of its "
                         f"saved state {next(iter(saved))}")
    config = run.config if resume is None else RunConfig.from_toml(resume["config_toml"])
    kept = kept_frames(run.frames[:n_frames], config)
    earlier = (int(run.provenance.get("carried_frames_dropped", 0)) if resume is None
               else int(resume.get("frames_dropped", 0)))
    dropped = earlier + n_frames - len(kept)

    under_way = checkpoint_path(source) in saved
    provenance = {**run.provenance, **({"status": "running"} if under_way else {})}
    if dropped:
        provenance["carried_frames_dropped"] = dropped
    series = ({name: (values, run.units[f"series/{name}"]) for name, values in run.series.items()}
              if resume is None else
              {name: (resume[f"series_{name}"], run.units[f"series/{name}"]) for name in run.series})
    whole = not under_way and run.wall is not None
    beside = dict(zip(_with_states(source)[1:], _with_states(target)[1:]))
    states = {beside[path]: _slim_state(state, kept) for path, state in saved.items() if state["n_frames"] <= n_frames}
    for stale in _with_states(target)[1:]:
        if stale not in states:
            stale.unlink(missing_ok=True)
    write_run(target, config_toml=run.config_toml, run_id=run.run_id, provenance=provenance,
              frames=[run.frames[k] for k in kept], series=series,
              profiles=_with_units(run.profiles, run.units, "profiles") if whole else None,
              wall=_with_units(run.wall, run.units, "wall") if whole else None,
              contact_stress=[run.contact_stress[k] for k in kept])
    written = tuple(path for path in (end_state_path(target), checkpoint_path(target)) if path in states)
    for path in written:  # the checkpoint last: it is what a resumed run reads first
        save_checkpoint(path, states[path])
    return SlimCopy(path=target, states=written, frames_kept=len(kept), frames_left_out=len(run.frames) - len(kept),
                    frames_dropped=dropped)


def _slim_state(state, kept):
    """A checkpoint or end state for the copy of the frames ``kept``: its frame count is that of the
    frames kept among its own, the others counted as dropped."""
    n_kept = sum(1 for k in kept if k < state["n_frames"])
    return {**state, "n_frames": n_kept,
            "frames_dropped": int(state.get("frames_dropped", 0)) + int(state["n_frames"]) - n_kept}


def _with_states(path):
    """A run file, its checkpoint and its end state."""
    return [path, checkpoint_path(path), end_state_path(path)]


def _same_file(a, b):
    return os.path.samefile(a, b) if a.exists() and b.exists() else a.resolve() == b.resolve()


def _with_units(values, units, group):
    """``values`` (name to array or scalar) of a run file's ``group`` as name to (value, units)."""
    return {name: (value, units[f"{group}/{name}"]) for name, value in values.items()}

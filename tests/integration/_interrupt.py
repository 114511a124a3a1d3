"""A chute run that dies mid-run, as a killed process would: for the resume and status tests."""
import pytest


def die_when(chute_run, stop, error=KeyboardInterrupt):
    """Execute ``chute_run`` until ``stop(chute_run)`` is true before a step, then raise ``error``
    without cleaning up (its last checkpoint stays, as a killed process leaves it)."""
    original = chute_run.sim.step

    def step():
        if stop(chute_run):
            raise error
        return original()

    chute_run.sim.step = step
    with pytest.raises(error):
        chute_run.execute(progress=False)

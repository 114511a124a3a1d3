"""An h_stop trial whose bed is still slowing is lengthened by the real run machinery: it ends bit
for bit like the longer run straight away, and a second call reuses its file without running."""
import pytest
from _chute_configs import SMALL
from _run_equality import assert_same_results

from granular_slip.analysis.hstop import protocol as hstop
from granular_slip.analysis.hstop import FLOWING, SLOWING, make_hstop_config, observation_chain, run_hstop_point
from granular_slip.campaign import run_name
from granular_slip.chute_run import ChuteRun, end_state_path
from granular_slip.config import RunConfig
from granular_slip.io.runfile import load_run

#: The integration tests' small chute (73 bodies), observed 0.06 s and averaged over its last 0.01 s;
#: the verdict window and longest observation scaled down with it (1 s and 6 s for the real protocol)
#: so that a trial may be lengthened twice, by 0.02 s each time.
BASE = RunConfig.from_dict({**SMALL, "run": {**SMALL["run"], "averaging_window": 0.01}})
WINDOW, LONGEST = 0.02, 0.1


@pytest.fixture
def small_protocol(monkeypatch):
    monkeypatch.setattr(hstop, "VERDICT_WINDOW", WINDOW)
    monkeypatch.setattr(hstop, "MAX_OBSERVATION", LONGEST)


def slowing_for(runs, monkeypatch):
    """Make the first ``runs`` verdicts 'slowing' and later ones 'flowing', whatever the bed does (the
    machinery is under test, not the verdict); returns the list of the judged series' last times [s]."""
    real, calls = hstop.flow_verdict, []

    def verdict(time, mean_velocity, **keys):
        calls.append(float(time[-1]))
        return (SLOWING if len(calls) <= runs else FLOWING), real(time, mean_velocity, **keys)[1]

    monkeypatch.setattr(hstop, "flow_verdict", verdict)
    return calls


def test_a_slowing_trial_is_lengthened_bit_for_bit(small_protocol, monkeypatch, tmp_path):
    chain = observation_chain(make_hstop_config(29.0, 6.0, BASE))
    assert [round(c.run.duration, 12) for c in chain] == [0.06, 0.08, 0.1]
    calls, restored = slowing_for(1, monkeypatch), []

    class Recorded(ChuteRun):
        def __init__(self, *args, **keys):
            super().__init__(*args, **keys)
            restored.append(self.restored_from)

    monkeypatch.setattr(hstop, "ChuteRun", Recorded)
    trial = run_hstop_point(29.0, 6.0, run_dir=tmp_path, base_config=BASE)
    # judged, lengthened once, judged again (the last sample falls within a sampling interval of the end)
    assert calls == pytest.approx([0.06, 0.08], abs=SMALL["run"]["sampling_interval"])
    assert (trial.verdict, trial.observed) == (FLOWING, pytest.approx(0.08))
    reference = tmp_path / "straight.h5"
    ChuteRun(chain[1], reference).execute(progress=False)
    path = tmp_path / f"{run_name(chain[0])}.h5"
    assert restored == [None, end_state_path(path)]  # the second run continued the first from its end state
    assert load_run(path).run_id == chain[1].run_id()
    assert_same_results(load_run(path), load_run(reference))

    # called again, the trial is judged from its complete file: nothing runs
    class NotToRun:
        def __init__(self, *args, **keys):
            raise AssertionError("a complete trial ran again")

    monkeypatch.setattr(hstop, "ChuteRun", NotToRun)
    again = run_hstop_point(29.0, 6.0, run_dir=tmp_path, base_config=BASE)
    assert again == trial


def test_a_trial_still_slowing_at_the_longest_observation_stays_slowing(small_protocol, monkeypatch, tmp_path):
    calls = slowing_for(10, monkeypatch)
    trial = run_hstop_point(29.0, 6.0, run_dir=tmp_path, base_config=BASE)
    assert calls == pytest.approx([0.06, 0.08, 0.1], abs=SMALL["run"]["sampling_interval"])
    assert (trial.verdict, trial.observed, trial.flowing) == (SLOWING, pytest.approx(LONGEST), False)


def test_an_averaging_window_longer_than_the_verdicts_is_refused_before_any_run(small_protocol, tmp_path):
    wide = RunConfig.from_dict({**SMALL, "run": {**SMALL["run"], "averaging_window": 0.03}})
    with pytest.raises(ValueError, match=r"run.averaging_window = 0.03 s is out of range: must be at most the "
                                         r"verdict's window, 0.02 s"):
        hstop.run_hstop_campaign([29.0], root=tmp_path, base_config=wide, progress=False)
    assert not (tmp_path / "runs").exists()

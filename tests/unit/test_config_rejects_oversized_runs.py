"""A configuration whose bed exceeds MAX_GRAINS, or whose run exceeds the machine's memory, is a
one-line ConfigError naming the key and the estimate; every committed configuration still
validates, with the run_id it had."""
from pathlib import Path

import pytest

from granular_slip import config as config_module
from granular_slip.chute import bed_grains, chute_scene
from granular_slip.config import (FRAME_BYTES, FRAME_BYTES_PER_GRAIN, MAX_GRAINS, ConfigError, RunConfig,
                                  estimate_run, load_config, machine_memory)

VALID = {
    "run": {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1},
}
DATA_CONFIGS = Path(__file__).resolve().parents[2] / "data" / "configs"


def refusal(**sections):
    """The one-line message of the ConfigError that ``VALID`` with ``sections`` merged in raises."""
    data = {name: dict(values) for name, values in VALID.items()}
    for name, values in sections.items():
        data.setdefault(name, {}).update(values)
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(data)
    message = str(exc_info.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(("chute", "named", "fragments"), [
    ({"height": 1e9}, "chute.height = 1000000000.0 is out of range", ("about 4.1e+10 grains", "PiB")),
    ({"length": 1e9}, "chute.length = 1000000000.0 is out of range", ("about 3.1e+10 grains",)),
    ({"height": 1e4, "length": 1e4}, "chute.height = 10000.0 and chute.length = 10000.0 are out of range",
     ("about 1.0e+08 grains", "TiB")),
    ({"height": 1e300, "length": 1e300}, "chute.height = 1e+300 and chute.length = 1e+300 are out of range",
     ("inf grains",)),
])
def test_a_bed_beyond_the_grain_ceiling_is_refused_naming_its_key(chute, named, fragments):
    message = refusal(chute=chute)
    assert message.startswith(named)
    assert f"more than the {MAX_GRAINS:.0e} grains a run may hold" in message
    for fragment in fragments:
        assert fragment in message


@pytest.mark.parametrize(("height", "length"), [(4.0, 8.0), (6.0, 12.0), (2.0, 5.0)])
def test_the_grain_estimate_is_the_number_of_grains_the_scene_places(height, length):
    config = RunConfig.from_dict({**VALID, "chute": {"height": height, "length": length}})
    assert chute_scene(config).n_bodies == max(1, round(bed_grains(height, length)))
    assert estimate_run(config).grains == max(1.0, bed_grains(height, length))


def test_the_frames_are_counted_twice_at_their_measured_size():
    config = RunConfig.from_dict(VALID)
    estimate = estimate_run(config)
    assert estimate.frames == pytest.approx(1.0 / 0.1 + 0.5 / 0.01 + 1)  # snapshots, the window's samples, the tilt
    assert estimate.frame_bytes == pytest.approx(2 * estimate.frames
                                                 * (estimate.grains * FRAME_BYTES_PER_GRAIN + FRAME_BYTES))


@pytest.fixture
def one_gib_machine(monkeypatch):
    """A machine of 1 GiB: runs may need 768 MiB."""
    monkeypatch.setattr(config_module, "machine_memory", lambda: 2**30)


@pytest.mark.parametrize(("sections", "named"), [
    ({"chute": {"height": 1000.0}}, "chute.height = 1000.0 is out of range"),
    ({"run": {"duration": 1e5, "snapshot_interval": 0.1}}, "run.duration = 100000.0 and run.snapshot_interval = 0.1"),
    ({"run": {"averaging_window": 1.0, "sampling_interval": 2e-4}},
     "run.averaging_window = 1.0 and run.sampling_interval = 0.0002"),
    ({"solver": {"dt": 1e-9}}, "solver.dt = 1e-09 is out of range"),
    ({"run": {"duration": 1e6, "snapshot_interval": 1e6, "averaging_window": 1.0}}, "run.duration = 1000000.0 is"),
])
def test_a_run_beyond_the_machine_memory_is_refused_naming_what_makes_it_large(one_gib_machine, sections, named):
    message = refusal(**sections)
    assert message.startswith(named)
    assert "more than the 768 MiB a run may use (75% of this machine's 1 GiB)" in message
    assert "in the engine" in message and "frames kept twice" in message and "steps" in message


def test_the_machine_memory_is_at_most_the_physical_memory():
    import os

    assert 0 < machine_memory() <= os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def test_every_committed_configuration_validates_and_keeps_its_run_id():
    paths = sorted(DATA_CONFIGS.rglob("*.toml"))
    assert paths
    for path in paths:
        load_config(path)
    # the run_id hashes the keys and values alone: the limits add no key
    assert RunConfig.from_dict(VALID).run_id() == "bee1db802292"
    assert RunConfig.from_dict({**VALID, "chute": {"height": 100.0, "length": 20.0}}).run_id() == "fae018c2549c"

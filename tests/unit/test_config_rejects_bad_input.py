"""Every bad value, key or section is a one-line ConfigError naming the key and what is allowed."""
import pytest
import tomli_w

from granular_slip.config import ConfigError, RunConfig, load_config

VALID = {
    "run": {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1},
}


def with_value(section, key, value):
    data = {name: dict(values) for name, values in VALID.items()}
    data.setdefault(section, {})[key] = value
    return data


def assert_one_line_naming(exc_info, *fragments):
    message = str(exc_info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message


BAD_VALUES = [
    ("particles", "shape", "round", "one of 'regular', 'elongated'"),
    ("particles", "elliptic_factor", 0.9, ">= 1"),
    ("particles", "n_vertices", 2, ">= 3"),
    ("particles", "n_vertices", 5.0, "an integer >= 3"),
    ("particles", "diameter", 0.0, "> 0"),
    ("particles", "diameter", float("inf"), "> 0"),
    ("particles", "polydispersity", 0.5, ">= 0 and < 0.5"),
    ("particles", "polydispersity", -0.1, ">= 0 and < 0.5"),
    ("particles", "density", -1000.0, "> 0"),
    ("particles", "friction", -0.3, ">= 0"),
    ("particles", "restitution", 1.5, ">= 0 and <= 1"),
    ("base", "friction", -1, ">= 0"),
    ("base", "friction", float("nan"), ">= 0"),
    ("base", "friction", "0.8", "a number >= 0"),
    ("base", "friction", True, "a number >= 0"),
    ("base", "restitution", -0.1, ">= 0 and <= 1"),
    ("chute", "angle_deg", 90.0, ">= 0 and < 90"),
    ("chute", "angle_deg", -1.0, ">= 0 and < 90"),
    ("chute", "height", 0.0, "> 0"),
    ("chute", "length", 4.0, ">= 5"),
    ("chute", "gravity", 0.0, "> 0"),
    ("chute", "launch_angle_deg", 90.0, ">= 0 and < 90"),
    ("chute", "launch_duration", 0.0, "> 0"),
    ("solver", "dt", -1e-4, "> 0"),
    ("solver", "dt_scaled", 0.0, "> 0"),
    ("solver", "theta", 0.4, ">= 0.5 and <= 1"),
    ("solver", "theta", 1.1, ">= 0.5 and <= 1"),
    ("solver", "tolerance", 1.0, "> 0 and < 1"),
    ("solver", "tolerance", 0.0, "> 0 and < 1"),
    ("solver", "max_iterations", 0, ">= 1"),
    ("solver", "criterion", "mean", "one of 'quad', 'maxm', 'qm16'"),
    ("solver", "alert_scaled", 0.0, "> 0"),
    ("solver", "max_displacement", 1.5, "> 0 and <= 1"),
    ("solver", "anderson_memory", -1, ">= 0"),
    ("solver", "anderson_memory", 2.5, "an integer >= 0"),
    ("solver", "anderson_period", 0, ">= 1"),
    ("particles", "vertex_axis", "diagonal", "one of 'minor', 'major'"),
    ("run", "duration", 0.0, "> 0"),
    ("run", "settle_duration", -0.5, "> 0"),
    ("run", "averaging_window", 0.0, "> 0"),
    ("run", "averaging_window", 2.0, "<= run.duration"),
    ("run", "sampling_interval", 0.0, "> 0"),
    ("run", "sampling_interval", 1e-5, ">= the time step"),
    ("run", "snapshot_interval", -1.0, "> 0"),
    ("run", "checkpoint_interval", 0, ">= 1"),
    ("run", "checkpoint_interval", 2.5, "an integer >= 1"),
    ("run", "seed", -1, ">= 0"),
    ("run", "slab_width", 0.0, "> 0"),
    ("run", "slab_width", 1.8, "two slab centres (k + 1/2) run.slab_width strictly inside the wall shear-rate band"),
]


@pytest.mark.parametrize(("section", "key", "value", "allowed"), BAD_VALUES)
def test_bad_value_is_rejected_naming_key_and_range(section, key, value, allowed):
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(with_value(section, key, value))
    assert_one_line_naming(exc_info, f"{section}.{key} = ", allowed)


@pytest.mark.parametrize(("shape", "factor", "allowed"), [("regular", 1.5, "1 for shape 'regular'"),
                                                          ("elongated", 1.0, "> 1 for shape 'elongated'")])
def test_elliptic_factor_must_match_the_shape(shape, factor, allowed):
    data = with_value("particles", "shape", shape)
    data["particles"]["elliptic_factor"] = factor
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(data)
    assert_one_line_naming(exc_info, "particles.elliptic_factor = ", allowed)


def test_dt_and_dt_scaled_are_exclusive():
    data = with_value("solver", "dt", 1e-4)
    data["solver"]["dt_scaled"] = 0.01
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(data)
    assert_one_line_naming(exc_info, "solver.dt and solver.dt_scaled", "at most one")


@pytest.mark.parametrize("key", ["launch_angle_deg", "launch_duration"])
def test_a_launch_needs_its_angle_and_its_duration(key):
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(with_value("chute", key, 0.2 if key == "launch_duration" else 35.0))
    assert_one_line_naming(exc_info, "chute.launch_angle_deg and chute.launch_duration", "both or neither")


# VALID observes 0.5 s (duration 1 s, window 0.5 s); its time step is 1.01e-4 s
@pytest.mark.parametrize("duration", [0.6, 5e-5])
def test_a_launch_must_last_a_step_and_end_before_the_window(duration):
    data = with_value("chute", "launch_angle_deg", 35.0)
    data["chute"]["launch_duration"] = duration
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(data)
    assert_one_line_naming(exc_info, f"chute.launch_duration = {duration!r}", ">= the time step",
                           "<= run.duration - run.averaging_window = 0.5 s")


# slabs centred inside the band (1 d, 4 d): of 1 d at 1.5, 2.5, 3.5 d (the second from 2 d), of 0.5 d at
# 1.25, 1.75, ... d (from 1.5 d), of 2.5 d at 1.25 and 3.75 d (from 2.5 d)
@pytest.mark.parametrize(("slab_width", "floor"), [(1.0, 2.0), (0.5, 1.5), (2.5, 2.5)])
def test_a_bed_below_the_second_slab_of_the_wall_band_is_rejected(slab_width, floor):
    data = with_value("run", "slab_width", slab_width)
    data["chute"] = {"height": floor}
    assert RunConfig.from_dict(data).chute.height == floor
    data["chute"] = {"height": floor - 0.01}
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(data)
    assert_one_line_naming(exc_info, f"chute.height = {floor - 0.01!r} is out of range",
                           f"must be >= {floor:g} with run.slab_width = {slab_width:g}", "wall shear-rate band")


def test_unknown_key_is_rejected_by_name():
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(with_value("particles", "diamter", 1e-3))
    assert_one_line_naming(exc_info, "particles.diamter", "diameter")


def test_unknown_section_is_rejected_by_name():
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(with_value("walls", "friction", 0.8))
    assert_one_line_naming(exc_info, "[walls]")


def test_section_that_is_not_a_table_is_rejected():
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(VALID | {"base": 0.8})
    assert_one_line_naming(exc_info, "base = 0.8", "[base]")


@pytest.mark.parametrize("key", ["duration", "averaging_window", "sampling_interval", "snapshot_interval"])
def test_missing_required_key_is_rejected_by_name(key):
    data = {"run": {name: value for name, value in VALID["run"].items() if name != key}}
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_dict(data)
    assert_one_line_naming(exc_info, f"run.{key}")


def test_invalid_toml_is_a_config_error():
    with pytest.raises(ConfigError) as exc_info:
        RunConfig.from_toml("[run]\nduration = = 1\n")
    assert_one_line_naming(exc_info, "invalid TOML", "line 2")


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(with_value("base", "friction", -1.0)))
    with pytest.raises(ConfigError) as exc_info:
        load_config(path)
    assert_one_line_naming(exc_info, str(path), "base.friction = -1.0 is out of range: must be >= 0")
    with pytest.raises(ConfigError) as exc_info:
        load_config(tmp_path / "missing.toml")
    assert_one_line_naming(exc_info, "missing.toml", "cannot read")

"""Small chute configurations for the integration tests, as TOML text."""
import tomli_w

#: Elongated pentagons, mu_pw = 0.8, theta = 29 degrees: the demo's grains on a
#: chute of 6 x 12 d_p (73 bodies), flowing for 0.06 s after a 0.2 s deposit.
SMALL = {
    "particles": {"shape": "elongated", "elliptic_factor": 1.5},
    "base": {"friction": 0.8},
    "chute": {"angle_deg": 29.0, "height": 6.0, "length": 12.0},
    "run": {"duration": 0.06, "settle_duration": 0.2, "averaging_window": 0.03, "sampling_interval": 0.002,
            "snapshot_interval": 0.01, "checkpoint_interval": 2000},
}


def chute_toml(template=SMALL, **sections):
    """TOML text of ``template`` with the keys of ``sections`` (section name to dict) replaced or added."""
    data = {name: dict(values) for name, values in template.items()}
    for name, values in sections.items():
        data.setdefault(name, {}).update(values)
    return tomli_w.dumps(data)


def write_config(directory, name="chute.toml", template=SMALL, **sections):
    """Write `chute_toml` to ``directory / name`` and return its path."""
    path = directory / name
    path.write_text(chute_toml(template, **sections), encoding="utf-8")
    return path

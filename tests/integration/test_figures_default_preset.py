"""The figures and the report show, without GRANULAR_SLIP_PRESET, the first of letter, paper and quick
whose results exist, and the variable chooses any preset."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "figures"))
import paths  # noqa: E402

sys.path.pop(0)


@pytest.mark.parametrize(("present", "shown"), [(("letter", "paper", "quick"), "letter"), (("paper", "quick"), "paper"),
                                                (("quick",), "quick"), ((), "quick"), (("letter",), "letter")])
def test_default_is_the_first_preset_with_results(tmp_path, monkeypatch, present, shown):
    monkeypatch.delenv("GRANULAR_SLIP_PRESET", raising=False)
    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    for name in present:
        (tmp_path / name).mkdir()
        (tmp_path / name / "runs.csv").write_text("name\n")
    assert paths.preset() == shown


def test_the_environment_variable_overrides(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    (tmp_path / "letter").mkdir()
    (tmp_path / "letter" / "runs.csv").write_text("name\n")
    monkeypatch.setenv("GRANULAR_SLIP_PRESET", "paper")
    assert paths.preset() == "paper"

"""atomic_write replaces the target only on success and never leaves a temporary file."""
import os

import pytest

from granular_slip.io.atomic import atomic_write


class Interrupted(Exception):
    pass


def test_success_replaces_the_target_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with atomic_write(target) as temporary:
        assert temporary.parent == tmp_path and temporary.name == f"out.txt.tmp-{os.getpid()}"
        temporary.write_text("new")
        assert target.read_text() == "old"
    assert target.read_text() == "new"
    assert sorted(tmp_path.iterdir()) == [target]


def test_exception_leaves_no_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(Interrupted):
        with atomic_write(target) as temporary:
            temporary.write_text("half")
            raise Interrupted
    assert list(tmp_path.iterdir()) == []


def test_exception_leaves_an_existing_target_unchanged(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(Interrupted):
        with atomic_write(target) as temporary:
            temporary.write_text("half")
            raise Interrupted
    assert target.read_text() == "old"
    assert sorted(tmp_path.iterdir()) == [target]


def test_writer_that_writes_nothing_fails_and_keeps_the_target(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(FileNotFoundError):
        with atomic_write(target):
            pass
    assert target.read_text() == "old"

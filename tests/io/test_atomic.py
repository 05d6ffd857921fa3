"""atomic_write: output appears whole or not at all, and bad folders fail early and clearly."""

import os

import pytest

from fray.io import atomic
from fray.io.atomic import OutputError, atomic_write, check_writable


def test_success_replaces_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.exr"
    target.write_text("old")
    with atomic_write(target) as temp:
        assert temp.parent == tmp_path
        assert temp.suffix == ".exr"  # writers pick the format from the extension
        assert temp.name.startswith(".out.tmp-")
        assert str(os.getpid()) in temp.name
        temp.write_text("new")
        assert target.read_text() == "old"  # nothing visible until the block succeeds
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.exr"]


def test_exception_leaves_no_file(tmp_path):
    target = tmp_path / "out.png"
    with pytest.raises(RuntimeError, match="boom"), atomic_write(target) as temp:
        temp.write_text("half")
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_exception_keeps_existing_file(tmp_path):
    target = tmp_path / "out.png"
    target.write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic_write(target) as temp:
        temp.write_text("half")
        raise KeyboardInterrupt
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.png"]


def test_concurrent_writers_get_distinct_temporaries(tmp_path):
    target = tmp_path / "out.exr"
    with atomic_write(target) as first, atomic_write(target) as second:
        assert first != second
        first.write_text("1")
        second.write_text("2")
    assert target.read_text() == "1"  # the outer block finishes last
    assert [p.name for p in tmp_path.iterdir()] == ["out.exr"]


def test_missing_folder(tmp_path):
    target = tmp_path / "nope" / "out.exr"
    with pytest.raises(OutputError, match="does not exist") as info:
        with atomic_write(target):
            pass
    assert str(target) in str(info.value)
    assert isinstance(info.value, ValueError)


def test_folder_is_a_file(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match="does not exist"):
        check_writable(tmp_path / "file" / "out.exr")


def test_target_is_a_directory(tmp_path):
    (tmp_path / "out.exr").mkdir()
    with pytest.raises(OutputError, match="is a directory"):
        check_writable(tmp_path / "out.exr")


def test_unwritable_folder_reported(tmp_path, monkeypatch):
    # root ignores permission bits, so fake the access check to test the message everywhere
    monkeypatch.setattr(atomic.os, "access", lambda path, mode: False)
    target = tmp_path / "out.exr"
    with pytest.raises(OutputError, match="not writable") as info:
        with atomic_write(target):
            pass
    assert str(target) in str(info.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_folder_real(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="not writable"), atomic_write(folder / "a.exr"):
            pass
    finally:
        folder.chmod(0o755)


def test_umask_applies_to_output(tmp_path):
    old = os.umask(0o022)
    try:
        with atomic_write(tmp_path / "out.txt") as temp:
            temp.write_text("x")
    finally:
        os.umask(old)
    assert (tmp_path / "out.txt").stat().st_mode & 0o777 == 0o644

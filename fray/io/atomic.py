"""Atomic file output: a render that fails or is interrupted never leaves a half-written file."""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["OutputError", "atomic_write", "check_writable"]

# Distinguishes temporaries of concurrent writers (threads) of the same path in one process.
_counter = itertools.count()


class OutputError(ValueError):
    """An output file cannot be written where it was asked for (missing or unwritable folder)."""


def _temp_name(path: Path, tag: str) -> str:
    """The temporary's file name: hidden, next to ``path``, keeping its extension last."""
    return f".{path.stem}.tmp-{tag}{path.suffix}"


# The longest tag _create_temp uses: a 7-digit pid and a counter well past any real use.
_LONGEST_TAG = "9999999-999999"


def check_writable(path: str | os.PathLike[str]) -> Path:
    """Fail early, before a long render, if ``path`` cannot be written; return it as a Path.

    Besides the folder, this checks the names: that of ``path`` and that of its
    temporary (longer by about 20 bytes) must both fit the file system's limit, or the
    write would fail only after the work is done.
    """
    if os.fspath(path) == "":
        raise OutputError("cannot write to an empty file name")
    path = Path(path)
    folder = path.parent
    try:
        name_max = os.pathconf(folder if folder.is_dir() else ".", "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    longest = max(len(os.fsencode(path.name)), len(os.fsencode(_temp_name(path, _LONGEST_TAG))))
    if longest > name_max:
        raise OutputError(
            f"cannot write {path}: the file name (with its temporary's) is longer than the "
            f"{name_max} bytes this file system allows"
        )
    if not folder.is_dir():
        raise OutputError(f"cannot write {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {path}: folder {folder} is not writable")
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a directory")
    return path


def _create_temp(path: Path) -> Path:
    """Create an empty temporary next to ``path``, keeping its extension last.

    Writers such as OpenEXR and Pillow choose the format from the extension, so
    ``out.exr`` gets ``.out.tmp-<pid>.exr``. The file is created with O_EXCL and
    mode 0o666 so that the umask applies as for any ordinary output file.
    """
    pid = os.getpid()
    while True:
        n = next(_counter)
        tag = f"{pid}" if n == 0 else f"{pid}-{n}"
        temp = path.with_name(_temp_name(path, tag))
        try:
            fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue  # stale temporary of a crashed run with the same pid, or another thread
        except OSError as exc:
            raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from exc
        os.close(fd)
        return temp


@contextmanager
def atomic_write(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path to write to; it replaces ``path`` only if the block succeeds.

    The temporary lives in the same folder so that ``os.replace`` is an atomic rename
    on the same filesystem. On any exception (KeyboardInterrupt included) it is removed
    and the exception propagates; an existing ``path`` is then left untouched.
    """
    path = check_writable(path)
    temp = _create_temp(path)
    try:
        yield temp
        try:
            os.replace(temp, path)
        except OSError as exc:
            raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from exc
    except BaseException:
        try:
            temp.unlink()
        except FileNotFoundError:
            pass
        raise

"""The save protocol of ``fray render``: once rows are rendered they are kept.

A save runs with the stop signals deferred, so Ctrl-C or SIGTERM meanwhile lets it
finish (each file appears whole through its temporary, or not at all) and is acted on
afterwards. If the image cannot be written where it was asked for (disk full, a
folder changed under the render), it is written instead as ``OUT.partial.exr``
beside it, or failing that in the system's temporary folder, and the error says where.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from .atomic import OutputError
from .signals import signals_deferred

__all__ = ["partial_path", "save_final", "save_partial"]


def partial_path(out: Path) -> Path:
    """Where an interrupted render's rows go: ``OUT.partial.exr`` beside ``OUT.exr``."""
    return out.with_name(out.stem + ".partial.exr")


def _fallbacks(target: Path) -> list[Path]:
    """Where else an image meant for ``target`` goes: the same name in the temporary folder."""
    return [Path(tempfile.gettempdir()) / target.name]


def _kept(what: str, exc: Exception, image, places: list[Path], half: bool) -> OutputError:
    """The error for a failed save, after writing ``image`` (EXR only) to the first of
    ``places`` that takes it."""
    last = exc
    for place in places:
        try:
            image.save(place, half=half, preview=False)
        except (OSError, ValueError) as again:
            last = again
            continue
        return OutputError(f"{exc}; the {what} was kept in {place}")
    return OutputError(f"{exc}; the {what} could not be kept anywhere ({last})")


def save_final(image, out: Path, half: bool, exposure: float,
               late: list[int]) -> list[Path]:
    """Save a finished render (EXR + PNG) with signals deferred into ``late``.

    Raises OutputError if it could not be written at ``out``; the image is then kept
    as described in the module's docstring and the message names where.
    """
    with signals_deferred(late):
        try:
            return image.save(out, half=half, exposure=exposure)
        except (OSError, ValueError) as exc:
            partial = partial_path(out)
            raise _kept("rendered image", exc, image, [partial, *_fallbacks(partial)],
                        half) from exc


def save_partial(image, out: Path, half: bool, late: list[int]) -> Path:
    """Save an interrupted render's finished rows to ``OUT.partial.exr`` (signals deferred).

    Raises OutputError naming where the rows went if that path could not be written.
    """
    target = partial_path(out)
    with signals_deferred(late):
        try:
            image.save(target, half=half, preview=False)
        except (OSError, ValueError) as exc:
            raise _kept("partial image", exc, image, _fallbacks(target), half) from exc
    return target

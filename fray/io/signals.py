"""Signals around output: a render stops on Ctrl-C or SIGTERM alike, and a save runs to
its end whatever arrives meanwhile, so finished rows are never lost to a signal."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["STOP_SIGNALS", "exit_code", "interrupt_on_stop", "signals_deferred"]

# The signals that ask fray to stop: Ctrl-C, kill's default, and a closed terminal.
STOP_SIGNALS = tuple(
    s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s is not None
)


def exit_code(signum: int) -> int:
    """128 + the signal's number, as a shell reports a process a signal stopped (130, 143)."""
    return 128 + int(signum)


@contextmanager
def _handlers(handler) -> Iterator[None]:
    """Install ``handler`` for the stop signals, restoring the previous ones afterwards.

    Python lets only the main thread set handlers; elsewhere (a test's worker thread)
    the block runs with the handlers it has.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextmanager
def interrupt_on_stop(received: list[int]) -> Iterator[list[int]]:
    """Within the block the first stop signal raises KeyboardInterrupt (as Ctrl-C does), so
    the renderer keeps its finished bands for SIGTERM too; later ones are only collected in
    ``received``, so that a second Ctrl-C cannot break off the keeping of those bands."""

    def handler(signum, _frame):
        received.append(signum)
        if len(received) == 1:
            raise KeyboardInterrupt

    with _handlers(handler):
        yield received


@contextmanager
def signals_deferred(received: list[int]) -> Iterator[list[int]]:
    """Within the block stop signals are only recorded in ``received``: the write in progress
    finishes (its temporary renamed or removed) and the caller acts on them afterwards."""

    def handler(signum, _frame):
        received.append(signum)

    with _handlers(handler):
        yield received

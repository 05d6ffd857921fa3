"""What every `fray` command shares: the one user-error type, argparse that fails in one
line, and the option types."""

from __future__ import annotations

import argparse

__all__ = ["CliError", "EXIT_BAD_INPUT"]


EXIT_BAD_INPUT = 2


SEED_LIMIT = 2**64  # the renderer's random numbers hash the seed as an unsigned 64-bit int


class CliError(Exception):
    """A failure the user can act on, printed as one line ``fray: error: <message>``."""


class Parser(argparse.ArgumentParser):
    """argparse, but a bad command line is one error line, not a usage block."""

    def error(self, message):
        raise CliError(f"{self.prog}: {message} (run '{self.prog} --help' for the options)")


def positive(kind):
    def conv(s):
        try:
            v = kind(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
        if v <= 0:
            raise argparse.ArgumentTypeError(f"must be positive, got {s}")
        return v
    return conv


def seed(s):
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {s!r}") from None
    if not 0 <= v < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"must be in 0..2**64-1, got {s}")
    return v


def exposure(s):
    from ..io.png import check_exposure

    try:
        return check_exposure(float(s))
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def threshold(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {s}")
    return v


def output(s):
    if not s:
        raise argparse.ArgumentTypeError("the output file name is empty")
    return s


def one_line(message: str) -> str:
    """A message from anywhere (an exception raised by a scene, say) on a single line."""
    return " / ".join(part.strip() for part in str(message).splitlines() if part.strip())


def output_path(given, default_name, suffixes, kind):
    """The output file: `given`, or renders/<default_name> (its folder made); its suffix
    one of `suffixes` (`kind` names them in the error), and checked writable before any
    work, so a failure cannot come after the work is done."""
    from pathlib import Path

    from ..io.atomic import check_writable

    out = Path(given) if given else Path("renders") / default_name
    if out.suffix.lower() not in suffixes:
        raise CliError(f"output must be {kind}, got {out}")
    try:
        if not given:
            out.parent.mkdir(parents=True, exist_ok=True)
        check_writable(out)
    except (OSError, ValueError) as e:
        raise CliError(str(e)) from e
    return out

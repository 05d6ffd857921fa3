"""The `fray` command: render scenes, images and meshes; one module per command family.

Every failure ends in one line, ``fray: error: <where>: <what>``, and exit status 2
(128 + the signal for an interrupt: 130 for Ctrl-C); ``--debug`` or FRAY_DEBUG=1 adds
the traceback. Everything that can be checked is checked before the first ray.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
import traceback
import warnings

import fray

from .common import EXIT_BAD_INPUT, CliError, Parser, one_line

__all__ = ["CliError", "main"]

# Each command family is a module of this package, imported only when its parser or its
# command is needed: a `fray render` builds and imports the render family alone
# (~15 ms of CPU less per process, measured). PARSERS lists, in `fray --help` order, the
# function adding each family's parsers with the commands it adds; COMMANDS the function
# running each command.
PARSERS = [
    ("render", "add_parsers", ("render", "scenes", "info")),
    ("animate", "_animate_parser", ("animate",)),
    ("image", "_image_parser", ("image",)),
    ("warmup", "_warmup_parser", ("warmup",)),
    ("swatches", "_swatches_parser", ("swatches",)),
    ("mesh", "_mesh_parser", ("mesh",)),
    ("mesh", "_particles_parser", ("particles",)),
    ("imageproc", "_filter_parser", ("filter",)),
    ("imageproc", "_synth_parser", ("synth",)),
    ("imageproc", "_snake_parser", ("snake",)),
    ("preview", "_preview_parser", ("preview",)),
]

COMMANDS = {
    "render": ("render", "_render"), "scenes": ("render", "_scenes"),
    "info": ("render", "_info"), "image": ("image", "_image"),
    "swatches": ("swatches", "_swatches"), "mesh": ("mesh", "_mesh"),
    "particles": ("mesh", "_particles"), "filter": ("imageproc", "_filter"),
    "synth": ("imageproc", "_synth"), "snake": ("imageproc", "_snake"),
    "warmup": ("warmup", "_warmup"), "animate": ("animate", "_animate"),
    "preview": ("preview", "_preview"),
}


def _function(module: str, name: str):
    return getattr(importlib.import_module(f".{module}", __name__), name)


def _parser(only: str | None = None):
    """The parser of every command, or with ``only`` of that command's family alone."""
    debug = Parser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an error (also FRAY_DEBUG=1)")
    p = Parser(prog="fray", description="Render scenes written as Python functions.",
               parents=[debug])
    sub = p.add_subparsers(dest="command")
    for module, name, commands in PARSERS:
        if only is None or only in commands:
            _function(module, name)(sub, debug)
    return p


def __getattr__(name):
    if name == "_FILTER_OPS":  # its test keeps the help text in step
        return _function("imageproc", "_FILTER_OPS")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _debugging(argv) -> bool:
    return os.environ.get("FRAY_DEBUG", "") not in ("", "0") or "--debug" in argv


def _run(argv) -> int:
    # The first word is the command, if it is one (the only option before it is --debug);
    # anything else (help, a mistake) gets the parser of every command.
    first = next((a for a in argv if not a.startswith("-")), None)
    args = _parser(first if first in COMMANDS else None).parse_args(argv)
    if args.command is None:
        args = _parser("render").parse_args(["render", *argv])
    run = _function(*COMMANDS[args.command])
    if args.command != "render":
        return run(args)
    # A render's scene and build make few cycles but many objects, and the collector's
    # full passes over them cost more than they free (fern depth 10: 0.7 of 2.5 s CPU,
    # same peak memory; measured); reference counting frees the rest.
    enabled = gc.isenabled()
    gc.disable()
    try:
        return run(args)
    finally:
        if enabled:
            fray._age_collector()
            gc.enable()


def main(argv=None) -> int:
    """Run the command line ``argv`` (default: sys.argv[1:]); return the exit status.

    With no ``argv`` this is the `fray` process itself, which ends here (`_leave`)."""
    if argv is not None:
        return _main([str(a) for a in argv])
    try:
        status = _main(sys.argv[1:])
    finally:
        # Interpreter exit runs one full collection over every object left (numba's
        # alone are some 300,000): 0.15 s of CPU measured, to free memory the OS takes
        # back anyway. Frozen objects are skipped.
        gc.freeze()
    return _leave(status)


def _leave(status: int) -> int:
    """End the process with ``status`` once its exit handlers have run and its output
    is flushed, without the interpreter's teardown of every module and object (~20 ms
    of a warm render's 0.35 s, measured: `bench/startup.py`): the OS frees the memory.

    Only where the main thread is the last Python thread: otherwise, or where a flush
    fails (a closed pipe), this returns and the interpreter exits as usual."""
    import atexit
    import threading

    run_exit_handlers = getattr(atexit, "_run_exitfuncs", None)  # CPython's
    if threading.active_count() > 1 or run_exit_handlers is None:
        return status
    run_exit_handlers()  # what a normal exit runs first (logging's flush, numba's)
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):
        return status
    os._exit(0 if status is None else int(status))


def _main(argv) -> int:
    debug = _debugging(argv)
    for stream in (sys.stdout, sys.stderr):  # file names that are not UTF-8 print escaped
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    try:
        with warnings.catch_warnings():
            if not debug:  # numpy's overflow/invalid-value notes from scene code are noise
                warnings.simplefilter("ignore", RuntimeWarning)
            return _run(argv)
    except CliError as e:
        if debug:
            traceback.print_exception(e.__cause__ or e.__context__ or e)
        print(f"fray: error: {one_line(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("fray: interrupted; nothing written", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `fray scenes | head -1`: the reader has all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no error at exit
        return 128 + 13  # as if killed by SIGPIPE
    except Exception as e:  # a bug in fray: still one line, the traceback on request
        if debug:
            traceback.print_exc()
        print(f"fray: error: internal error: {type(e).__name__}: {one_line(e)} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return EXIT_BAD_INPUT


"""The `fray` command: render scenes, images and meshes; one module per command family.

Every failure ends in one line, ``fray: error: <where>: <what>``, and exit status 2
(128 + the signal for an interrupt: 130 for Ctrl-C); ``--debug`` or FRAY_DEBUG=1 adds
the traceback. Everything that can be checked is checked before the first ray.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import traceback
import warnings

from . import animate, image, imageproc, mesh, preview, render, swatches, warmup
from .common import EXIT_BAD_INPUT, CliError, Parser, one_line
from .imageproc import _FILTER_OPS  # noqa: F401  (its test keeps the help text in step)

__all__ = ["CliError", "main"]


def _parser():
    debug = Parser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an error (also FRAY_DEBUG=1)")
    p = Parser(prog="fray", description="Render scenes written as Python functions.",
               parents=[debug])
    sub = p.add_subparsers(dest="command")
    render.add_parsers(sub, debug)
    animate._animate_parser(sub, debug)
    image._image_parser(sub, debug)
    warmup._warmup_parser(sub, debug)
    swatches._swatches_parser(sub, debug)
    mesh._mesh_parser(sub, debug)
    mesh._particles_parser(sub, debug)
    imageproc._filter_parser(sub, debug)
    imageproc._synth_parser(sub, debug)
    imageproc._snake_parser(sub, debug)
    preview._preview_parser(sub, debug)
    return p


COMMANDS = {
    "render": render._render, "scenes": render._scenes, "info": render._info,
    "image": image._image, "swatches": swatches._swatches, "mesh": mesh._mesh,
    "particles": mesh._particles, "filter": imageproc._filter, "synth": imageproc._synth,
    "snake": imageproc._snake, "warmup": warmup._warmup, "animate": animate._animate,
    "preview": preview._preview,
}


def _debugging(argv) -> bool:
    return os.environ.get("FRAY_DEBUG", "") not in ("", "0") or "--debug" in argv


def _run(argv) -> int:
    args = _parser().parse_args(argv)
    if args.command is None:
        args = _parser().parse_args(["render", *argv])
    if args.command != "render":
        return COMMANDS[args.command](args)
    # A render's scene and build make few cycles but many objects, and the collector's
    # full passes over them cost more than they free (fern depth 10: 0.7 of 2.5 s CPU,
    # same peak memory; measured); reference counting frees the rest.
    enabled = gc.isenabled()
    gc.disable()
    try:
        return COMMANDS[args.command](args)
    finally:
        if enabled:
            gc.enable()


def main(argv=None) -> int:
    """Run the command line ``argv`` (default: sys.argv[1:]); return the exit status."""
    if argv is not None:
        return _main([str(a) for a in argv])
    try:  # the `fray` process itself: it ends when this returns
        return _main(sys.argv[1:])
    finally:
        # Interpreter exit runs one full collection over every object left (numba's
        # alone are some 300,000): 0.15 s of CPU measured, to free memory the OS takes
        # back anyway. Frozen objects are skipped.
        gc.freeze()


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


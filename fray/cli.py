"""The `fray` command: render a scene module, list bundled scenes, describe an EXR file.

Every failure ends in one line, ``fray: error: <where>: <what>``, and exit status 2
(128 + the signal for an interrupt: 130 for Ctrl-C); ``--debug`` or FRAY_DEBUG=1 adds
the traceback. Everything that can be checked is checked before the first ray.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
import warnings
from pathlib import Path

__all__ = ["CliError", "main"]

EXIT_BAD_INPUT = 2
SEED_LIMIT = 2**64  # the renderer's random numbers hash the seed as an unsigned 64-bit int


class CliError(Exception):
    """A failure the user can act on, printed as one line ``fray: error: <message>``."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a bad command line is one error line, not a usage block."""

    def error(self, message):
        raise CliError(f"{self.prog}: {message} (run '{self.prog} --help' for the options)")


def _positive(kind):
    def conv(s):
        try:
            v = kind(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
        if v <= 0:
            raise argparse.ArgumentTypeError(f"must be positive, got {s}")
        return v
    return conv


def _seed(s):
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {s!r}") from None
    if not 0 <= v < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"must be in 0..2**64-1, got {s}")
    return v


def _exposure(s):
    from .io.png import check_exposure

    try:
        return check_exposure(float(s))
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _threshold(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {s}")
    return v


def _output(s):
    if not s:
        raise argparse.ArgumentTypeError("the output file name is empty")
    return s


def _integrators():
    from .engine.integrators import INTEGRATORS

    return sorted(INTEGRATORS)


def _parser():
    debug = _Parser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an error (also FRAY_DEBUG=1)")
    p = _Parser(prog="fray", description="Render scenes written as Python functions.",
                parents=[debug])
    sub = p.add_subparsers(dest="command")
    r = sub.add_parser("render", help="render a scene module to EXR and a PNG preview",
                       parents=[debug])
    r.add_argument("scene", nargs="?", default="showcase",
                   help="path to a .py scene module, or the name of a bundled scene "
                        "(default: showcase)")
    r.add_argument("-o", "--output", type=_output,
                   help="output .exr (default: renders/<scene>.exr)")
    r.add_argument("-W", "--width", type=_positive(int), default=640)
    r.add_argument("-H", "--height", type=_positive(int), default=480)
    r.add_argument("--spp", type=_positive(int), default=1, help="samples per pixel")
    r.add_argument("--aa", type=_threshold, default=None, metavar="THRESHOLD",
                   help="adaptive anti-aliasing: refine pixels whose colour differs from a "
                        "neighbour's by more than THRESHOLD (|dR|+|dG|+|dB|, like POV-Ray's "
                        "+A0.3)")
    r.add_argument("--aa-depth", type=_positive(int), default=2, metavar="D",
                   help="refinement levels of --aa (level L adds 4**L samples; default 2)")
    r.add_argument("--seed", type=_seed, default=0)
    r.add_argument("--threads", type=_positive(int), default=None)
    r.add_argument("--integrator", choices=_integrators(), default="whitted",
                   help="how radiance is computed (default: whitted)")
    r.add_argument("--half", action="store_true", help="write half-float colour channels")
    r.add_argument("--exposure", type=_exposure, default=0.0,
                   help="PNG preview exposure (stops)")
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the scene's scene() (repeatable)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    sub.add_parser("scenes", help="list the bundled scenes", parents=[debug])
    i = sub.add_parser("info", help="describe an EXR file: size, channels, metadata",
                       parents=[debug])
    i.add_argument("file")
    _image_parser(sub, debug)
    _warmup_parser(sub, debug)
    return p


def _scenes(_args):
    from .scene.loader import list_scenes

    for name, doc in list_scenes():
        print(f"{name:20s} {doc}")
    return 0


def _info(args):
    from .io.info import describe_exr

    try:
        text = describe_exr(args.file)
    except (OSError, ValueError) as e:
        raise CliError(str(e)) from e
    print(text)
    return 0


# What the renderer holds per sample of a band (ray, hit record, scattered rays, colour:
# about 70 float64 values), per light sample of it (shadow ray, colour, visibility) and
# per pixel of the image (beauty and AOVs in float64, their float32 copies, the encoders).
_BYTES_PER_SAMPLE = 600
_BYTES_PER_LIGHT_SAMPLE = 160
_BYTES_PER_PIXEL = 250


def _available_memory() -> int | None:
    """Bytes the system can give without swapping (MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, AttributeError):
        return None


def _check_memory(scene, width, height, spp):
    """Refuse up front a render whose band buffers cannot be had, instead of failing (or
    swapping) mid-render. Mirrors the renderer's band size (about 65536 samples)."""
    light_samples = sum(getattr(li, "samples", 1) for li in scene.lights)
    rows = max(1, min(height, 65536 // max(1, width * spp) + 1))
    need = (rows * width * spp * (_BYTES_PER_SAMPLE + _BYTES_PER_LIGHT_SAMPLE * light_samples)
            + width * height * _BYTES_PER_PIXEL)
    have = _available_memory()
    if have is not None and need > have:
        raise CliError(f"render: {width}x{height} at {spp} spp with {light_samples} light "
                       f"samples needs about {need / 2**30:.1f} GiB of memory, "
                       f"{have / 2**30:.1f} GiB is available; lower --spp or the light samples")


def _outputs(args, path):
    """The EXR, PNG and partial paths, each checked writable before anything is rendered."""
    from .io.atomic import check_writable
    from .io.keep import partial_path

    out = Path(args.output) if args.output else Path("renders") / f"{path.stem}.exr"
    if out.suffix.lower() != ".exr":
        raise CliError(f"output must be an .exr file, got {out}")
    try:
        if not args.output:
            out.parent.mkdir(parents=True, exist_ok=True)
        for target in (out, out.with_suffix(".png"), partial_path(out)):
            check_writable(target)
    except (OSError, ValueError) as e:
        raise CliError(str(e)) from e
    return out


def _load(args):
    """Check the sizes, find and run the scene module: (scene, its path, output path)."""
    from .engine.renderer import _check_aa, _check_size
    from .scene.loader import SceneError, find_scene, load_scene, parse_sets

    try:
        _check_size(args.width, args.height, args.spp)
        _check_aa(args.aa, args.aa_depth, args.spp)
    except ValueError as e:
        raise CliError(f"render: {e}") from e
    try:
        params = parse_sets(args.sets)
        path = find_scene(args.scene)
        out = _outputs(args, path)
        scene, _ = load_scene(str(path), params)
    except SceneError as e:
        raise CliError(str(e)) from e
    _check_memory(scene, args.width, args.height, args.spp)
    return scene, path, out


def _report_interrupt(signals, what) -> int:
    """Say what an interrupt left behind; the exit status (128 + the first signal)."""
    from .io.signals import exit_code

    print(f"fray: interrupted {what}", file=sys.stderr)
    return exit_code(signals[0]) if signals else 130


def _render(args):
    import signal

    import fray  # --threads goes to fray.render (numba.set_num_threads), not the env

    from .io.atomic import OutputError
    from .io.keep import save_final
    from .io.signals import interrupt_on_stop, signals_deferred
    from .scene.loader import where

    try:
        scene, path, out = _load(args)
    except KeyboardInterrupt:
        return _report_interrupt([signal.SIGINT], "while loading the scene; nothing written")

    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=args.height, unit="row", desc=path.stem, file=sys.stderr,
                   delay=1.0, leave=False)

    def progress(done, total):
        if bar is not None:
            bar.n = done
            bar.refresh()

    received: list[int] = []  # signals during the render (the first stops it)
    late: list[int] = []  # signals after it, while the image is saved
    with signals_deferred(late):  # from the last row to the last byte saved
        try:
            with interrupt_on_stop(received):
                img = fray.render(scene, args.width, args.height, spp=args.spp,
                                  seed=args.seed, threads=args.threads, progress=progress,
                                  scene_path=str(path), integrator=args.integrator,
                                  aa=args.aa, aa_depth=args.aa_depth)
        except fray.RenderInterrupted as e:
            return _keep_partial(e.image, out, args, received, late)
        except KeyboardInterrupt:  # before the first band: nothing to keep
            return _report_interrupt(received, "before any row was rendered; nothing written")
        except Exception as e:  # raised by the scene's code (a field) or about its content
            raise CliError(f"{where(e, path)}: {type(e).__name__}: {e}") from e
        finally:
            if bar is not None:
                bar.close()
        try:
            written = save_final(img, out, args.half, args.exposure, late)
        except OutputError as e:
            raise CliError(str(e)) from e
    st = img.stats
    spp = f"{args.spp} spp" if args.aa is None else \
        f"aa {args.aa:g} ({img.metadata['samples'] / (args.width * args.height):.2f} spp)"
    print(f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, "
          f"{spp}, {img.metadata['render_time']:.2f} s", file=sys.stderr)
    if st.step_limit:
        print(f"fray: warning: {st.step_limit} rays hit the implicit tracer's step limit",
              file=sys.stderr)
    if st.nan_rays:
        print(f"fray: warning: the field was undefined (NaN) along {st.nan_rays} rays; "
              "those regions are treated as outside", file=sys.stderr)
    if late:
        return _report_interrupt(late, "while saving; the save was finished first")
    return 0


def _keep_partial(image, out, args, received, late) -> int:
    """Save an interrupted render's finished rows (none: write nothing); the exit status."""
    from .io.atomic import OutputError
    from .io.keep import save_partial

    rows = image.metadata["rows_done"]
    if rows == 0:
        return _report_interrupt(received, "before any row was rendered; nothing written")
    try:
        partial = save_partial(image, out, args.half, late)
    except OutputError as e:
        raise CliError(str(e)) from e
    return _report_interrupt(received, f"after {rows} of {args.height} rows; "
                             f"partial image written to {partial}")


def _one_line(message: str) -> str:
    """A message from anywhere (an exception raised by a scene, say) on a single line."""
    return " / ".join(part.strip() for part in str(message).splitlines() if part.strip())


def _image_parser(sub, debug):
    m = sub.add_parser("image", help="render a functional image module (image(**params)) "
                       "to EXR and a PNG preview", parents=[debug])
    m.add_argument("module", help="path to a .py module defining image(**params) -> a "
                   "function (x, y) -> colour, or the name of one in scenes/")
    m.add_argument("-o", "--output", type=_output,
                   help="output .exr (default: renders/<module>.exr)")
    m.add_argument("-W", "--width", type=_positive(int), default=640)
    m.add_argument("-H", "--height", type=_positive(int), default=320)
    m.add_argument("--spp", type=_positive(int), default=4, help="samples per pixel")
    m.add_argument("--seed", type=_seed, default=0)
    m.add_argument("--backend", choices=("auto", "tape", "numpy"), default="auto")
    m.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the module's image() (repeatable)")


def _image(args):
    """`fray image`: load the module's image(), render it, save EXR (float) + PNG."""
    from .image import ImageError, render_image
    from .io.atomic import check_writable
    from .scene.loader import SceneError, load_scene, parse_sets

    try:
        fn, path = load_scene(args.module, parse_sets(args.sets), entry="image")
        if not callable(fn):
            raise SceneError(f"{path}: image() returned {type(fn).__name__}, expected a "
                             "function (x, y) -> colour")
        out = Path(args.output) if args.output else Path("renders") / f"{path.stem}.exr"
        if out.suffix.lower() != ".exr":
            raise SceneError(f"output must be an .exr file, got {out}")
        if not args.output:
            out.parent.mkdir(parents=True, exist_ok=True)
        check_writable(out)
        img = render_image(fn, args.width, args.height, spp=args.spp, seed=args.seed,
                           backend=args.backend, metadata={"scene": str(path)})
        written = img.save(out)
    except (SceneError, ImageError, OSError, ValueError) as e:
        raise CliError(str(e)) from e
    print(f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, {args.spp} "
          f"spp, {img.metadata['image_backend']}, {img.metadata['render_time']:.2f} s",
          file=sys.stderr)
    return 0


def _warmup_parser(sub, debug):
    w = sub.add_parser("warmup", help="compile (or load) every render kernel once, so the "
                       "first real render does not wait for numba", parents=[debug])
    w.add_argument("scenes", nargs="*", help="bundled scenes or .py files to warm up on "
                   "(default: every bundled scene)")


def _compile_progress(prefix):
    """A numba event listener printing one line per kernel compiled (outermost only), so
    a first run that compiles for minutes shows what it is doing."""
    import time

    from numba.core import event

    class Progress(event.Listener):
        depth = 0

        def on_start(self, ev):
            if self.depth == 0:
                self.t0 = time.perf_counter()
            self.depth += 1

        def on_end(self, ev):
            self.depth -= 1
            if self.depth == 0:
                name = getattr(ev.data.get("dispatcher"), "py_func", None)
                name = getattr(name, "__qualname__", "kernel")
                print(f"{prefix}compiled {name} ({time.perf_counter() - self.t0:.1f} s)",
                      file=sys.stderr, flush=True)

    return event.install_listener("numba:compile", Progress())


def _warmup(args):
    """`fray warmup`: render each scene at 8x6, once with --aa 0, printing a progress line
    per scene and per kernel compiled; numba caches what it compiles, so later processes
    only load it."""
    import time

    import fray

    from .scene.loader import SceneError, list_scenes, load_scene

    names = args.scenes or [name for name, _ in list_scenes()]
    start = time.perf_counter()
    for i, name in enumerate(names, 1):
        print(f"fray warmup: [{i}/{len(names)}] {name}", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        try:
            scene, _ = load_scene(name)
            with _compile_progress("fray warmup:   "):
                fray.render(scene, 8, 6, aa=0.0, aa_depth=1)
        except SceneError as e:
            raise CliError(f"warmup: {e}") from e
        print(f"fray warmup: [{i}/{len(names)}] {name} ready in "
              f"{time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    print(f"fray warmup: {len(names)} scenes in {time.perf_counter() - start:.1f} s",
          file=sys.stderr)
    return 0


def _debugging(argv) -> bool:
    return os.environ.get("FRAY_DEBUG", "") not in ("", "0") or "--debug" in argv


def _run(argv) -> int:
    args = _parser().parse_args(argv)
    if args.command is None:
        args = _parser().parse_args(["render", *argv])
    return {"render": _render, "scenes": _scenes, "info": _info,
            "image": _image, "warmup": _warmup}[args.command](args)


def main(argv=None) -> int:
    """Run the command line ``argv`` (default: sys.argv[1:]); return the exit status."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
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
        print(f"fray: error: {_one_line(e)}", file=sys.stderr)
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
        print(f"fray: error: internal error: {type(e).__name__}: {_one_line(e)} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())

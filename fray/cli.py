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
    _filter_parser(sub, debug)
    _synth_parser(sub, debug)
    _snake_parser(sub, debug)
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
    from .engine.renderer import _check_size
    from .scene.loader import SceneError, find_scene, load_scene, parse_sets

    try:
        _check_size(args.width, args.height, args.spp)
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
                                  scene_path=str(path), integrator=args.integrator)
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
    print(f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, "
          f"{args.spp} spp, {img.metadata['render_time']:.2f} s", file=sys.stderr)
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


def _exr_output(path: str) -> Path:
    """An output .exr path, checked writable with its PNG preview before any work."""
    from .io.atomic import check_writable

    out = Path(path)
    if out.suffix.lower() != ".exr":
        raise CliError(f"output must be an .exr file, got {out}")
    try:
        check_writable(out)
        check_writable(out.with_suffix(".png"))
    except (OSError, ValueError) as e:
        raise CliError(str(e)) from e
    return out


def _progress_bar(total, desc, quiet):
    """A tqdm bar on stderr and the progress(done, total) callback that moves it."""
    if quiet:
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, file=sys.stderr, delay=1.0, leave=False)

    def progress(done, _total):
        bar.update(done - bar.n)  # update, not refresh: tqdm's mininterval limits redraws

    return bar, progress


# fray.image.chain.describe_ops(), written out so that building the parser does not
# import scipy (half a second on every command); a test keeps the two equal.
_FILTER_OPS = ("box:size; gaussian:sigma; binomial:order; unsharp:sigma,amount; sobel; "
               "scharr; laplacian; median:size; bilateral:sigma_space,sigma_range; "
               "erode:radius; dilate:radius; open:radius; close:radius; gradient:radius; "
               "tophat:radius")


def _filter_parser(sub, debug):
    f = sub.add_parser("filter", help="apply a chain of image filters to an EXR or PNG "
                       "(float EXR out, PNG preview)", parents=[debug])
    f.add_argument("input", help="an .exr (alpha and AOVs kept) or a PNG/JPEG (linearised)")
    f.add_argument("-o", "--output", type=_output, required=True, help="output .exr")
    f.add_argument("--op", dest="ops", action="append", default=[], metavar="NAME:ARGS",
                   help="a filter, applied in order (repeatable); add ',mode=wrap' etc. for "
                        f"the border. Ops: {_FILTER_OPS}")


def _filter(args):
    """`fray filter`: parse the whole chain first, then read, filter and save."""
    import time

    from .image import ImageError, load_image
    from .image.chain import parse_chain
    from .io.atomic import OutputError

    try:
        if not args.ops:
            raise ImageError("filter: give at least one --op (e.g. --op gaussian:2)")
        chain = parse_chain(args.ops)
        out = _exr_output(args.output)
        img = load_image(args.input)
        t0 = time.perf_counter()
        img.beauty = chain(img.beauty).astype("float32")
        img.metadata["filter"] = " ".join(args.ops)
        written = img.save(out)
    except (ImageError, OutputError) as e:
        raise CliError(f"filter: {e}") from e
    print(f"{' and '.join(str(w) for w in written)}: {img.width}x{img.height}, "
          f"{len(args.ops)} op(s), {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    return 0


def _synth_parser(sub, debug):
    s = sub.add_parser("synth", help="Heeger-Bergen texture synthesis from a sample image",
                       parents=[debug])
    s.add_argument("sample", help="an .exr or PNG/JPEG sample, or skimage:NAME for a "
                   "texture bundled with scikit-image (brick, grass, gravel)")
    s.add_argument("-o", "--output", type=_output, required=True, help="output .exr")
    s.add_argument("-W", "--width", type=_positive(int), default=256)
    s.add_argument("-H", "--height", type=_positive(int), default=256)
    s.add_argument("--seed", type=_seed, default=0)
    s.add_argument("--iterations", type=_positive(int), default=5)
    s.add_argument("--levels", type=_positive(int), default=None,
                   help="pyramid levels (default: coarsest band ~8 pixels)")
    s.add_argument("--tileable", action="store_true", help="wrap borders: the output tiles")
    s.add_argument("--quiet", action="store_true", help="no progress bar")


_SKIMAGE_TEXTURES = ("brick", "grass", "gravel")


def _synth(args):
    """`fray synth`: the sample's band histograms on noise of the asked size."""
    import numpy as np

    from .engine.image import Image
    from .image import ImageError, load_image, synthesize
    from .io.atomic import OutputError

    bar = None
    try:
        out = _exr_output(args.output)
        if args.sample.startswith("skimage:"):
            name = args.sample.split(":", 1)[1]
            if name not in _SKIMAGE_TEXTURES:
                raise ImageError(f"unknown bundled texture {name!r}; one of "
                                 f"{', '.join(_SKIMAGE_TEXTURES)}")
            from skimage import data

            from .image.colour import srgb_to_linear

            sample = srgb_to_linear(getattr(data, name)().astype(np.float32) / 255)
        else:
            sample = load_image(args.sample).beauty
            if np.ptp(sample, axis=2).max() == 0:
                sample = sample[..., 0]  # grey: one channel to synthesise, not three
        bar, progress = _progress_bar(args.iterations * (1 if sample.ndim == 2 else 3),
                                      "synth", args.quiet)
        tex = synthesize(sample, args.width, args.height, seed=args.seed,
                         iterations=args.iterations, levels=args.levels,
                         tileable=args.tileable, progress=progress)
        rgb = np.repeat(tex[..., None], 3, axis=2) if tex.ndim == 2 else tex
        written = Image(rgb, metadata={"sample": args.sample, "seed": args.seed}).save(out)
    except (ImageError, OutputError) as e:
        raise CliError(f"synth: {e}") from e
    finally:
        if bar is not None:
            bar.close()
    print(f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, "
          f"{args.iterations} iterations, seed {args.seed}", file=sys.stderr)
    return 0


def _snake_parser(sub, debug):
    s = sub.add_parser("snake", help="fit an active contour (GVF snake) to an image, "
                       "written as SVG", parents=[debug])
    s.add_argument("input", help="an .exr or PNG/JPEG")
    s.add_argument("-o", "--output", type=_output, required=True, help="output .svg")
    s.add_argument("--init", default=None, metavar="circle:CX,CY,R",
                   help="the starting circle in pixels (default: around the whole image)")
    s.add_argument("--points", type=_positive(int), default=100)
    s.add_argument("--alpha", type=float, default=0.05, help="elasticity")
    s.add_argument("--beta", type=float, default=0.05, help="rigidity")
    s.add_argument("--sigma", type=_positive(float), default=2.0, help="edge-map blur")
    s.add_argument("--balloon", type=float, default=0.0,
                   help="pressure along the normal: < 0 shrinks onto an object from far "
                        "outside (try -0.2), > 0 inflates")
    s.add_argument("--iterations", type=_positive(int), default=1000)
    s.add_argument("--quiet", action="store_true", help="no progress bar")


def _circle(spec, w, h):
    if spec is None:
        return w / 2, h / 2, 0.48 * min(w, h)
    kind, _, rest = spec.partition(":")
    try:
        if kind != "circle":
            raise ValueError
        cx, cy, r = (float(v) for v in rest.split(","))
    except ValueError:
        raise CliError(f"snake: --init must be circle:CX,CY,R in pixels, got {spec!r}") from None
    if not r > 0:
        raise CliError(f"snake: the initial circle's radius must be > 0, got {r:g}")
    return cx, cy, r


def _snake(args):
    """`fray snake`: the contour as an SVG polygon over the image's pixel grid."""
    from .image import ImageError, circle_contour, load_image, snake
    from .io.atomic import OutputError, atomic_write, check_writable

    out = Path(args.output)
    if out.suffix.lower() != ".svg":
        raise CliError(f"snake: output must be an .svg file, got {out}")
    bar = None
    try:
        check_writable(out)
        img = load_image(args.input)
        cx, cy, r = _circle(args.init, img.width, img.height)
        bar, progress = _progress_bar(args.iterations, "snake", args.quiet)
        contour = snake(img.beauty, circle_contour(cx, cy, r, args.points), alpha=args.alpha,
                        beta=args.beta, sigma=args.sigma, balloon=args.balloon,
                        iterations=args.iterations,
                        progress=progress)
        points = " ".join(f"{x:.2f},{y:.2f}" for x, y in contour)
        with atomic_write(out) as tmp:
            tmp.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="{img.width}" '
                           f'height="{img.height}" viewBox="0 0 {img.width} {img.height}">\n'
                           f'<polygon points="{points}" fill="none" stroke="red" '
                           'stroke-width="1"/>\n</svg>\n', encoding="utf-8")
    except (ImageError, OutputError, OSError) as e:
        raise CliError(f"snake: {e}") from e
    finally:
        if bar is not None:
            bar.close()
    print(f"{out}: {len(contour)} points", file=sys.stderr)
    return 0


def _debugging(argv) -> bool:
    return os.environ.get("FRAY_DEBUG", "") not in ("", "0") or "--debug" in argv


def _run(argv) -> int:
    args = _parser().parse_args(argv)
    if args.command is None:
        args = _parser().parse_args(["render", *argv])
    return {"render": _render, "scenes": _scenes, "info": _info,
            "image": _image,
            "filter": _filter,
            "synth": _synth,
            "snake": _snake}[args.command](args)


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

"""`fray filter`, `fray synth` and `fray snake`: image processing on EXR and PNG files."""

from __future__ import annotations

import sys
from pathlib import Path

from .common import CliError, output, positive, seed


def _exr_output(path: str) -> Path:
    """An output .exr path, checked writable with its PNG preview before any work."""
    from ..io.atomic import check_writable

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
    f.add_argument("-o", "--output", type=output, required=True, help="output .exr")
    f.add_argument("--op", dest="ops", action="append", default=[], metavar="NAME:ARGS",
                   help="a filter, applied in order (repeatable); add ',mode=wrap' etc. for "
                        f"the border. Ops: {_FILTER_OPS}")


def _filter(args):
    """`fray filter`: parse the whole chain first, then read, filter and save."""
    import time

    from ..image import ImageError, load_image
    from ..image.chain import parse_chain
    from ..io.atomic import OutputError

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
    s.add_argument("-o", "--output", type=output, required=True, help="output .exr")
    s.add_argument("-W", "--width", type=positive(int), default=256)
    s.add_argument("-H", "--height", type=positive(int), default=256)
    s.add_argument("--seed", type=seed, default=0)
    s.add_argument("--iterations", type=positive(int), default=5)
    s.add_argument("--levels", type=positive(int), default=None,
                   help="pyramid levels (default: coarsest band ~8 pixels)")
    s.add_argument("--tileable", action="store_true", help="wrap borders: the output tiles")
    s.add_argument("--quiet", action="store_true", help="no progress bar")


_SKIMAGE_TEXTURES = ("brick", "grass", "gravel")


def _synth(args):
    """`fray synth`: the sample's band histograms on noise of the asked size."""
    import numpy as np

    from ..engine.image import Image
    from ..image import ImageError, load_image, synthesize
    from ..io.atomic import OutputError

    bar = None
    try:
        out = _exr_output(args.output)
        if args.sample.startswith("skimage:"):
            name = args.sample.split(":", 1)[1]
            if name not in _SKIMAGE_TEXTURES:
                raise ImageError(f"unknown bundled texture {name!r}; one of "
                                 f"{', '.join(_SKIMAGE_TEXTURES)}")
            from skimage import data

            from ..image.colour import srgb_to_linear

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
    s.add_argument("-o", "--output", type=output, required=True, help="output .svg")
    s.add_argument("--init", default=None, metavar="circle:CX,CY,R",
                   help="the starting circle in pixels (default: around the whole image)")
    s.add_argument("--points", type=positive(int), default=100)
    s.add_argument("--alpha", type=float, default=0.05, help="elasticity")
    s.add_argument("--beta", type=float, default=0.05, help="rigidity")
    s.add_argument("--sigma", type=positive(float), default=2.0, help="edge-map blur")
    s.add_argument("--balloon", type=float, default=0.0,
                   help="pressure along the normal: < 0 shrinks onto an object from far "
                        "outside (try -0.2), > 0 inflates")
    s.add_argument("--iterations", type=positive(int), default=1000)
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
    from ..image import ImageError, circle_contour, load_image, snake
    from ..io.atomic import OutputError, atomic_write, check_writable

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

"""`fray image`: a functional image module (image(**params)) to EXR and a PNG preview."""

from __future__ import annotations

import sys

from .common import CliError, output, output_path, positive, seed


def _image_parser(sub, debug):
    m = sub.add_parser("image", help="render a functional image module (image(**params)) "
                       "to EXR and a PNG preview", parents=[debug])
    m.add_argument("module", help="path to a .py module defining image(**params) -> a "
                   "function (x, y) -> colour, or the name of one in scenes/")
    m.add_argument("-o", "--output", type=output,
                   help="output .exr (default: renders/<module>.exr)")
    m.add_argument("-W", "--width", type=positive(int), default=640)
    m.add_argument("-H", "--height", type=positive(int), default=320)
    m.add_argument("--spp", type=positive(int), default=4, help="samples per pixel")
    m.add_argument("--seed", type=seed, default=0)
    m.add_argument("--backend", choices=("auto", "tape", "numpy"), default="auto")
    m.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the module's image() (repeatable)")


def _image(args):
    """`fray image`: load the module's image(), render it, save EXR (float) + PNG."""
    from ..image import ImageError, render_image
    from ..scene.loader import SceneError, load_scene, parse_sets

    try:
        fn, path = load_scene(args.module, parse_sets(args.sets), entry="image")
        if not callable(fn):
            raise SceneError(f"{path}: image() returned {type(fn).__name__}, expected a "
                             "function (x, y) -> colour")
        out = output_path(args.output, f"{path.stem}.exr", (".exr",), "an .exr file")
        img = render_image(fn, args.width, args.height, spp=args.spp, seed=args.seed,
                           backend=args.backend, metadata={"scene": str(path)})
        written = img.save(out)
    except (SceneError, ImageError, OSError, ValueError) as e:
        raise CliError(str(e)) from e
    print(f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, {args.spp} "
          f"spp, {img.metadata['image_backend']}, {img.metadata['render_time']:.2f} s",
          file=sys.stderr)
    return 0

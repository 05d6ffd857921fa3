"""`fray swatches`: the material library's labelled contact sheet."""

from __future__ import annotations

import sys
from pathlib import Path

from .common import CliError, output, positive


def _swatches_parser(sub, debug):
    m = sub.add_parser("swatches", help="render every library material (fray.materials) on "
                       "a sphere into a labelled contact sheet (EXR + PNG)", parents=[debug])
    m.add_argument("-o", "--output", type=output, default="renders/swatches.exr",
                   help="output .exr (default: renders/swatches.exr); the PNG is beside it")
    m.add_argument("--cell", type=positive(int), default=128, help="pixels per swatch")
    m.add_argument("--spp", type=positive(int), default=2, help="samples per pixel")
    m.add_argument("--columns", type=positive(int), default=8)
    m.add_argument("--family", action="append", default=[],
                   help="only this family (woods, stones, ...; repeatable)")


def _swatches(args):
    """`fray swatches`: the material library's contact sheet, labels drawn into the PNG
    and the names in the EXR metadata."""
    from ..io.atomic import check_writable
    from ..materials import FAMILIES, library
    from ..materials.swatches import label_png, sheet

    out = Path(args.output)
    if out.suffix.lower() != ".exr":
        raise CliError(f"output must be an .exr file, got {out}")
    bad = [f for f in args.family if f not in FAMILIES]
    if bad:
        raise CliError(f"swatches: unknown family {bad[0]!r}; families are "
                       f"{', '.join(FAMILIES)}")
    mats = {f"{fam}.{n}": m for fam, ms in library().items()
            if not args.family or fam in args.family for n, m in ms.items()}
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        check_writable(out)
        img, names = sheet(mats, cell=args.cell, spp=args.spp, columns=args.columns)
        written = img.save(out)
        label_png(out.with_suffix(".png"), names, args.cell, args.columns)
    except (OSError, ValueError, TypeError) as e:
        raise CliError(str(e)) from e
    print(f"{' and '.join(str(w) for w in written)}: {len(names)} materials", file=sys.stderr)
    return 0

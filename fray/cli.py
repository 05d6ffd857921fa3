"""The `fray` command: render a scene module, list bundled scenes, describe an EXR file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .engine.integrators import INTEGRATORS

__all__ = ["main"]

EXIT_BAD_INPUT = 2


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


def _parser():
    p = argparse.ArgumentParser(prog="fray", description="Render scenes written as Python "
                                "functions.")
    sub = p.add_subparsers(dest="command")
    r = sub.add_parser("render", help="render a scene module to EXR and a PNG preview")
    r.add_argument("scene", nargs="?", default="showcase",
                   help="path to a .py scene module, or the name of a bundled scene "
                        "(default: showcase)")
    r.add_argument("-o", "--output", help="output .exr (default: renders/<scene>.exr)")
    r.add_argument("-W", "--width", type=_positive(int), default=640)
    r.add_argument("-H", "--height", type=_positive(int), default=480)
    r.add_argument("--spp", type=_positive(int), default=1, help="samples per pixel")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--threads", type=_positive(int), default=None)
    r.add_argument("--integrator", choices=sorted(INTEGRATORS), default="whitted",
                   help="how radiance is computed (default: whitted)")
    r.add_argument("--half", action="store_true", help="write half-float colour channels")
    r.add_argument("--exposure", type=float, default=0.0, help="PNG preview exposure (stops)")
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the scene's scene() (repeatable)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    sub.add_parser("scenes", help="list the bundled scenes")
    i = sub.add_parser("info", help="describe an EXR file: size, channels, metadata")
    i.add_argument("file")
    return p


def _fail(msg):
    print(f"fray: error: {msg}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _render(args):
    import fray  # --threads goes to fray.render (numba.set_num_threads), not the env

    from .io.atomic import check_writable
    from .scene.loader import SceneError, load_scene, parse_sets

    try:
        params = parse_sets(args.sets)
        scene, path = load_scene(args.scene, params)
    except SceneError as e:
        return _fail(str(e))
    out = Path(args.output) if args.output else Path("renders") / f"{path.stem}.exr"
    if out.suffix.lower() != ".exr":
        return _fail(f"output must be an .exr file, got {out}")
    try:
        if not args.output:
            out.parent.mkdir(parents=True, exist_ok=True)
        check_writable(out)
    except (OSError, ValueError) as e:
        return _fail(str(e))

    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=args.height, unit="row", desc=path.stem, file=sys.stderr,
                   delay=1.0, leave=False)

    def progress(done, total):
        if bar is not None:
            bar.n = done
            bar.refresh()

    try:
        img = fray.render(scene, args.width, args.height, spp=args.spp, seed=args.seed,
                          threads=args.threads, progress=progress, scene_path=str(path),
                          integrator=args.integrator)
    except fray.RenderInterrupted as e:
        if bar is not None:
            bar.close()
        partial = out.with_name(out.stem + ".partial.exr")
        e.image.save(partial, half=args.half, exposure=args.exposure, preview=False)
        print(f"fray: interrupted after {e.image.metadata['rows_done']} of {args.height} "
              f"rows; partial image written to {partial}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:  # before the first band: nothing to keep
        if bar is not None:
            bar.close()
        print("fray: interrupted before any row was rendered; nothing written",
              file=sys.stderr)
        return 130
    except (TypeError, ValueError) as e:
        if bar is not None:
            bar.close()
        return _fail(f"{path}: {e}")
    if bar is not None:
        bar.close()
    written = img.save(out, half=args.half, exposure=args.exposure)
    st = img.stats
    msg = f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, " \
          f"{args.spp} spp, {img.metadata['render_time']:.2f} s"
    print(msg, file=sys.stderr)
    if st.step_limit:
        print(f"fray: warning: {st.step_limit} rays hit the implicit tracer's step limit",
              file=sys.stderr)
    if st.nan_rays:
        print(f"fray: warning: the field was undefined (NaN) along {st.nan_rays} rays; "
              "those regions are treated as outside", file=sys.stderr)
    return 0


def _scenes(_args):
    from .scene.loader import list_scenes

    for name, doc in list_scenes():
        print(f"{name:20s} {doc}")
    return 0


def _info(args):
    from .io.info import describe_exr

    try:
        print(describe_exr(args.file))
    except (OSError, ValueError) as e:
        return _fail(str(e))
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.command is None:
        args = _parser().parse_args(["render", *(argv or [])])
    return {"render": _render, "scenes": _scenes, "info": _info}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())

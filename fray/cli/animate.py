"""`fray animate` (a scene's frames as time goes by), and the tiled still of
`fray render --dask/--workers`: the commands whose work can run on Dask.

Frames are written one file each (`frame_####.exr`), atomically, by whoever renders
them (this process, or a worker on the shared folder); frames already on disk are
skipped unless --force, so a stopped animation goes on where it was. A still on Dask is
cut into tiles that the client puts together (`fray.distributed.assembly`).
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from pathlib import Path

from .common import CliError, output, positive

_HASHES = re.compile(r"#+")


def _frames(s):
    """A:B, the frames A..B-1 (as a Python range)."""
    a, sep, b = s.partition(":")
    try:
        lo, hi = int(a), int(b)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected FIRST:END (e.g. 0:120), got {s!r}") \
            from None
    if not sep or not 0 <= lo < hi:
        raise argparse.ArgumentTypeError(f"expected 0 <= FIRST < END, got {s!r}")
    return range(lo, hi)


def _animate_parser(sub, debug):
    """`animate`: the options of `render` (from a parser of its own, since argparse's
    parents share their actions), and the frames'."""
    from . import render

    own = argparse.ArgumentParser(add_help=False).add_subparsers()
    render.add_parsers(own, debug)
    a = sub.add_parser("animate", parents=[own.choices["render"]], add_help=False,
                       conflict_handler="resolve",
                       help="render a scene's frames over time (scene(t=, frame=))")
    a.add_argument("-o", "--output", type=output, metavar="PATTERN",
                   help="frame files, #### standing for the frame number "
                        "(default: renders/<scene>/frame_####.exr)")
    a.add_argument("--frames", type=_frames, default=range(0, 24), metavar="FIRST:END",
                   help="the frames FIRST..END-1 (default 0:24)")
    a.add_argument("--fps", type=positive(float), default=24.0,
                   help="frames per second: frame n is at t = n / fps (default 24)")
    a.add_argument("--force", action="store_true", help="render frames already on disk")
    a.add_argument("--video", metavar="OUT.mp4",
                   help="encode the frames into this H.264 video (--exposure applies)")


def _pattern(args, path):
    """The frame path pattern, checked: one run of '#', an .exr file, a writable folder."""
    from ..io.atomic import check_writable

    pattern = args.output or str(Path("renders") / path.stem / "frame_####.exr")
    runs = _HASHES.findall(Path(pattern).name)
    if len(runs) != 1 or "#" in str(Path(pattern).parent):
        raise CliError(f"output {pattern}: the file name needs one run of # for the frame "
                       "number (e.g. out/frame_####.exr)")
    if Path(pattern).suffix.lower() != ".exr":
        raise CliError(f"output must be .exr files, got {pattern}")
    folder = Path(pattern).parent.resolve()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        check_writable(_frame_path(pattern, 0))
        if args.video:
            if Path(args.video).suffix.lower() not in (".mp4", ".mkv", ".mov"):
                raise CliError(f"--video must be an .mp4, .mkv or .mov file, got {args.video}")
            check_writable(args.video)
    except (OSError, ValueError) as e:
        raise CliError(str(e)) from e
    return str(folder / Path(pattern).name)


def _frame_path(pattern, n):
    """`pattern` with its run of # replaced by `n`, zero-padded to the run's length."""
    return _HASHES.sub(lambda m: f"{n:0{len(m.group())}d}", pattern)


def _takes_time(path):
    """Whether the module's scene() has a parameter t or frame (read, not run)."""
    try:
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    except (OSError, SyntaxError, ValueError):
        return True  # loading it says what is wrong
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == "scene":
            names = {a.arg for a in node.args.args + node.args.kwonlyargs}
            return bool(names & {"t", "frame"})
    return True


def _job(args, path, threads):
    from ..distributed.tasks import make_job
    from ..scene.loader import parse_sets

    return make_job(path, parse_sets(args.sets), width=args.width, height=args.height,
                    spp=args.spp, seed=args.seed, integrator=args.integrator,
                    sampler=getattr(args, "sampler", None), aa=args.aa,
                    aa_depth=args.aa_depth, half=args.half, denoise=args.denoise,
                    fps=getattr(args, "fps", 24.0), threads=threads)


def _plan(args):
    """Check everything before the first ray: sizes, the scene at the first frame, the
    outputs. Returns (job, [(frame, path) to render], [all frame paths])."""
    from ..distributed.cluster import check_arguments
    from ..engine.renderer import _check_aa, _check_size
    from ..scene.loader import SceneError, find_scene, load_scene, parse_sets

    check_arguments(args)
    try:
        _check_size(args.width, args.height, args.spp, args.seed)
        _check_aa(args.aa, args.aa_depth, args.spp)
    except ValueError as e:
        raise CliError(f"animate: {e}") from e
    try:
        params = parse_sets(args.sets)
        if {"t", "frame"} & set(params):
            raise CliError("animate: t and frame come from --frames and --fps, not --set")
        path = find_scene(args.scene)
        if not _takes_time(path):
            raise CliError(f"animate: {path}: scene() takes neither t nor frame, so every "
                           "frame would be the same image")
        pattern = _pattern(args, path)
        first = args.frames[0]
        load_scene(str(path), params, t=first / args.fps, frame=first)
    except SceneError as e:
        raise CliError(str(e)) from e
    threads = 1 if (args.dask or args.workers) else args.threads
    job = _job(args, path, threads)
    paths = [(n, _frame_path(pattern, n)) for n in args.frames]
    todo = [(n, p) for n, p in paths if args.force or not Path(p).exists()]
    return job, todo, [p for _, p in paths]


def _animate(args):
    from ..distributed.tasks import frame_key, render_frame
    from ..io.signals import interrupt_on_stop
    from .render import _report_interrupt

    job, todo, paths = _plan(args)
    skipped = len(paths) - len(todo)
    if skipped:
        print(f"fray: {skipped} of {len(paths)} frames already on disk (--force renders "
              "them again)", file=sys.stderr)
    done: list[dict] = []
    received: list[int] = []
    try:
        with interrupt_on_stop(received):  # SIGTERM too
            if args.dask or args.workers:
                _on_dask(args, done.append, "frame", [
                    (render_frame, (job, n, p), frame_key(job, n)) for n, p in todo])
            else:
                _in_process(args, done.append, [(render_frame, (job, n, p)) for n, p in todo])
    except KeyboardInterrupt:
        return _report_interrupt(received, f"after {len(done)} of {len(todo)} frames; the "
                                 f"finished ones are in {Path(paths[0]).parent}")
    seconds = sum(d["render_time"] for d in done)
    print(f"{Path(paths[0]).parent}: {len(done)} frames rendered ({seconds:.2f} s of "
          f"rendering), {skipped} kept", file=sys.stderr)
    if args.video:
        from ..distributed.assembly import encode_video

        try:
            encode_video(paths, args.video, args.fps, args.exposure)
        except (OSError, ValueError) as e:
            raise CliError(f"--video {args.video}: {e}") from e
        print(f"{args.video}: {len(paths)} frames at {args.fps:g} fps", file=sys.stderr)
    return 0


def _in_process(args, on_done, calls):
    """Run `calls` [(fn, args)] here, one after another, with a progress bar."""
    from ..scene.loader import SceneError

    bar = None
    if not args.quiet and calls:
        from tqdm import tqdm

        bar = tqdm(total=len(calls), unit="frame", file=sys.stderr, delay=1.0, leave=False)
    try:
        for fn, fn_args in calls:
            on_done(fn(*fn_args))
            if bar is not None:
                bar.update()
    except SceneError as e:
        raise CliError(str(e)) from e
    finally:
        if bar is not None:
            bar.close()


def _on_dask(args, on_done, unit, calls):
    """Submit `calls` [(fn, args, key)] to the cluster of the options and hand each result
    to `on_done` as it comes; task errors and time-outs become one CliError line."""
    from ..distributed.cluster import connect_from_args
    from ..distributed.progress import WorkTimeout, run_all
    from ..scene.loader import SceneError

    if not calls:
        return
    with connect_from_args(args) as client:
        futures = [client.submit(fn, *fn_args, key=key, pure=True) for fn, fn_args, key in calls]
        try:
            run_all(client, futures, on_done, args.timeout, desc=Path(args.scene).stem,
                    unit=unit, quiet=args.quiet)
        except (SceneError, WorkTimeout) as e:
            raise CliError(str(e)) from e
        except (KeyboardInterrupt, CliError):
            raise
        except Exception as e:  # KilledWorker, a lost scheduler: Dask's own words
            raise CliError(f"dask: {type(e).__name__}: {e}") from e


def render_tiled(args, load):
    """`fray render --dask/--workers`: the still as tiles on the cluster, assembled here
    into the single-process image; Ctrl-C keeps the finished tiles (OUT.partial.exr)."""
    from ..distributed.assembly import Mosaic, tile_grid
    from ..distributed.cluster import check_arguments
    from ..distributed.tasks import render_tile, tile_key
    from ..io.atomic import OutputError
    from ..io.keep import save_final, save_partial
    from ..io.signals import interrupt_on_stop
    from .render import _report_interrupt

    check_arguments(args)
    _scene, path, out = load(args)
    job = _job(args, path, 1)
    grid = tile_grid(args.width, args.height, args.tile)
    mosaic = Mosaic(args.width, args.height)
    calls = [(render_tile, (job, region), tile_key(job, r, c))
             for (r, c), region in grid]
    received: list[int] = []
    late: list[int] = []
    try:
        with interrupt_on_stop(received):
            _on_dask(args, mosaic.add, "tile", calls)
    except KeyboardInterrupt:
        if mosaic.tiles == 0:
            return _report_interrupt(received, "before any tile was rendered; nothing written")
        try:
            partial = save_partial(mosaic.image(len(grid)), out, args.half, late)
        except OutputError as e:
            raise CliError(str(e)) from e
        return _report_interrupt(received, f"after {mosaic.tiles} of {len(grid)} tiles; "
                                 f"partial image written to {partial}")
    img = mosaic.image(len(grid))
    if args.denoise:  # the whole image at once: OIDN per tile would leave seams
        from ..engine.denoise import denoise_image

        img = denoise_image(img)
    try:
        written = save_final(img, out, args.half, args.exposure, late)
    except OutputError as e:
        raise CliError(str(e)) from e
    print(f"{' and '.join(str(w) for w in written)}: {args.width}x{args.height}, "
          f"{len(grid)} tiles, {img.metadata['render_time']:.2f} s", file=sys.stderr)
    return _report_interrupt(late, "while saving; the save was finished first") if late else 0

"""`fray render`, `fray scenes` and `fray info`: everything checked before the first ray,
signal-safe saves."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .common import CliError, exposure, output, positive, seed, threshold


def _integrators():
    from ..engine.integrators import INTEGRATORS

    return sorted(INTEGRATORS)


def add_parsers(sub, debug):
    """`render`, `scenes` and `info`."""
    r = sub.add_parser("render", help="render a scene module to EXR and a PNG preview",
                       parents=[debug])
    r.add_argument("scene", nargs="?", default="showcase",
                   help="path to a .py scene module, or the name of a bundled scene "
                        "(default: showcase)")
    r.add_argument("-o", "--output", type=output,
                   help="output .exr (default: renders/<scene>.exr)")
    r.add_argument("-W", "--width", type=positive(int), default=640)
    r.add_argument("-H", "--height", type=positive(int), default=480)
    r.add_argument("--spp", type=positive(int), default=1,
                   help="samples per pixel (default 1: a quick preview at pixel centres; "
                        "16 for a final, anti-aliased image)")
    r.add_argument("--aa", type=threshold, default=None, metavar="THRESHOLD",
                   help="adaptive anti-aliasing: refine pixels whose colour differs from a "
                        "neighbour's by more than THRESHOLD (|dR|+|dG|+|dB|, like POV-Ray's "
                        "+A0.3)")
    r.add_argument("--aa-depth", type=positive(int), default=2, metavar="D",
                   help="refinement levels of --aa (level L adds 4**L samples; default 2)")
    r.add_argument("--seed", type=seed, default=0)
    r.add_argument("--threads", type=positive(int), default=None)
    r.add_argument("--integrator", choices=_integrators(), default=None,
                   help="how radiance is computed (default: the scene's, else whitted)")
    from ..scene.scene import SAMPLERS

    r.add_argument("--sampler", choices=SAMPLERS, default=None,
                   help="the path integrator's random numbers (default: the scene's, else "
                        "sobol: low-discrepancy; independent: a hash per dimension)")
    r.add_argument("--denoise", action="store_true",
                   help="denoise the beauty with Open Image Denoise (the noisy one is kept "
                        "as the EXR layer noisy)")
    r.add_argument("--half", action="store_true", help="write half-float colour channels")
    r.add_argument("--exposure", type=exposure, default=0.0,
                   help="PNG preview exposure (stops)")
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the scene's scene() (repeatable)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    from ..distributed.cluster import add_cluster_arguments  # --dask, --workers: tiles

    add_cluster_arguments(r)
    sub.add_parser("scenes", help="list the bundled scenes", parents=[debug])
    i = sub.add_parser("info", help="describe an EXR file: size, channels, metadata",
                       parents=[debug])
    i.add_argument("file")


def _scenes(_args):
    from ..scene.loader import list_scenes

    for name, doc in list_scenes():
        print(f"{name:20s} {doc}")
    return 0


def _info(args):
    from ..io.info import describe_exr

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
    from ..io.atomic import check_writable
    from ..io.keep import partial_path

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
    from ..engine.renderer import _check_aa, _check_size
    from ..scene.loader import SceneError, find_scene, load_scene, parse_sets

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
    if getattr(args, "sampler", None):
        from dataclasses import replace

        scene = replace(scene, sampler=args.sampler)
    return scene, path, out


def _report_interrupt(signals, what) -> int:
    """Say what an interrupt left behind; the exit status (128 + the first signal)."""
    from ..io.signals import exit_code

    print(f"fray: interrupted {what}", file=sys.stderr)
    return exit_code(signals[0]) if signals else 130


def _render(args):
    if args.dask or args.workers:  # a still as tiles on Dask, assembled here
        from .animate import render_tiled

        return render_tiled(args, _load)
    import signal

    import fray  # --threads goes to fray.render (numba.set_num_threads), not the env

    from ..io.atomic import OutputError
    from ..io.keep import save_final
    from ..io.signals import interrupt_on_stop, signals_deferred
    from ..scene.loader import where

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
                                  aa=args.aa, aa_depth=args.aa_depth, denoise=args.denoise)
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
    from ..io.atomic import OutputError
    from ..io.keep import save_partial

    rows = image.metadata["rows_done"]
    if rows == 0:
        return _report_interrupt(received, "before any row was rendered; nothing written")
    try:
        partial = save_partial(image, out, args.half, late)
    except OutputError as e:
        raise CliError(str(e)) from e
    return _report_interrupt(received, f"after {rows} of {args.height} rows; "
                             f"partial image written to {partial}")

"""`fray warmup`: compile (or load) every render kernel once, with a line per kernel, so
that a fresh install's first real render does not sit silently waiting for numba."""

from __future__ import annotations

import sys

from .common import CliError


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

    from ..scene.loader import SceneError, list_scenes, load_scene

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

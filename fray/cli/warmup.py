"""`fray warmup`: compile (or load) every render kernel once, with a line per kernel, so
that a fresh install's first real render does not sit silently waiting for numba; and
write fray's bytecode where Python writes none itself."""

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


def _write_bytecode():
    """Byte-compile fray's modules, as pip does for a regular install: where Python
    writes no bytecode itself (PYTHONDONTWRITEBYTECODE, an editable install), every
    process would compile fray from source, ~0.06 s of CPU (measured). Python reads
    the files there and checks each against its source; a folder it cannot write is
    left as it is."""
    import compileall
    import os

    import fray

    compileall.compile_dir(os.path.dirname(fray.__file__), quiet=2)


def _warmup(args):
    """`fray warmup`: fray's bytecode, then each scene rendered at 8x6, once with --aa 0,
    with a progress line per scene and per kernel compiled; numba caches what it
    compiles, so later processes only load it."""
    import time

    import fray

    from ..scene.loader import SceneError, list_scenes, load_scene

    names = args.scenes or [name for name, _ in list_scenes()]
    start = time.perf_counter()
    _write_bytecode()
    for i, name in enumerate(names, 1):
        print(f"fray warmup: [{i}/{len(names)}] {name}", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        try:
            scene, _ = load_scene(name)
            with _compile_progress("fray warmup:   "):
                fray.render(scene, 8, 6, aa=0.0, aa_depth=2)
        except SceneError as e:
            raise CliError(f"warmup: {e}") from e
        print(f"fray warmup: [{i}/{len(names)}] {name} ready in "
              f"{time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    print(f"fray warmup: {len(names)} scenes in {time.perf_counter() - start:.1f} s",
          file=sys.stderr)
    return 0

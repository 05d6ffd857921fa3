"""The scene a preview follows: reload it with the local modules it imports, read its
parameters from `scene()`'s signature, and watch its folder for saves."""

from __future__ import annotations

import ast
import functools
import importlib
import importlib.util
import sys
from collections.abc import AsyncIterator
from dataclasses import dataclass
from pathlib import Path

from ..scene.loader import find_scene, load_scene

__all__ = ["Param", "SceneSource", "parameters", "watch"]

_FRAY = Path(__file__).resolve().parents[1]  # fray's own modules are never reloaded


@dataclass(frozen=True)
class Param:
    """A parameter of `scene()`: its name, control kind (number, integer, bool, colour,
    text, literal) and default as a Python literal's text (None: no usable default)."""

    name: str
    kind: str
    default: str | None

    def as_dict(self):
        return {"name": self.name, "kind": self.kind, "default": self.default}


def _kind(value) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, tuple | list) and len(value) == 3 and all(
            isinstance(c, int | float) and not isinstance(c, bool) and 0 <= c <= 1
            for c in value):
        return "colour"
    return "literal"


def parameters(path: Path) -> list[Param]:
    """The parameters of the module's top-level `scene()`, read from its source without
    running it (so a module that fails to import still shows its controls). Defaults that
    are not literals (a call, a name) give a literal control with no default."""
    try:
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    except (OSError, SyntaxError, ValueError):
        return []
    fn = next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "scene"),
              None)
    if fn is None:
        return []
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    pairs = list(zip(positional, defaults, strict=True)) + list(
        zip(a.kwonlyargs, a.kw_defaults, strict=True))
    out = []
    for arg, node in pairs:
        if arg.arg in ("self", "cls"):
            continue
        try:
            value = ast.literal_eval(node) if node is not None else None
        except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
            out.append(Param(arg.arg, "literal", None))
            continue
        if node is None:
            out.append(Param(arg.arg, "literal", None))
        else:
            out.append(Param(arg.arg, _kind(value), repr(value)))
    return out


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


@functools.lru_cache(maxsize=4096)
def _resolved(file: str) -> Path:
    return Path(file).resolve()  # cached: resolving ~1000 module files costs ~20 ms


def _modules_now() -> dict:
    """A copy of sys.modules. The render runs on a worker thread while other threads
    may import: a copy taken while one does raises "dictionary changed size during
    iteration" (seen once in the test suite, under load); it is taken again."""
    while True:
        try:
            return sys.modules.copy()
        except RuntimeError:
            continue


def _local_modules(folder: Path) -> list[str]:
    """Names in sys.modules whose file lies under `folder` (fray's own excepted)."""
    names = []
    for name, module in _modules_now().items():
        file = getattr(module, "__file__", None)
        if not isinstance(file, str):
            continue
        p = _resolved(file)
        if _inside(p, folder) and not _inside(p, _FRAY):
            names.append(name)
    return names


def _forget_bytecode(paths) -> None:
    """Delete the cached bytecode of changed sources: Python trusts a .pyc whose recorded
    source mtime (whole seconds) and size match, so an edit of the same length within
    the same second (a colour 0.8 -> 0.2) would otherwise load the old code."""
    for p in paths:
        if str(p).endswith(".py"):
            try:
                Path(importlib.util.cache_from_source(str(p))).unlink(missing_ok=True)
            except (OSError, ValueError, NotImplementedError):
                pass


class SceneSource:
    """One scene module (a path or a bundled name), loaded afresh on every `load`."""

    def __init__(self, spec: str):
        self.path = find_scene(spec).resolve()
        self.folder = self.path.parent

    def parameters(self) -> list[Param]:
        return parameters(self.path)

    def load(self, params: dict, changed=()):
        """(scene, path): the module run again with `params`, after dropping from
        sys.modules every module under the scene's folder, so that a save of a helper
        it imports takes effect too. Raises SceneError."""
        _forget_bytecode([*changed, self.path])
        for name in _local_modules(self.folder):
            del sys.modules[name]
        importlib.invalidate_caches()
        writes, sys.dont_write_bytecode = sys.dont_write_bytecode, True
        try:
            return load_scene(str(self.path), params)
        finally:
            sys.dont_write_bytecode = writes


async def watch(folder: Path, stop=None) -> AsyncIterator[set[Path]]:
    """Yield the set of changed paths under `folder` after each burst of changes. The
    folder, not the file, is watched: editors save by writing a new file and renaming it
    over the old one, which a watch on the file would lose after the first save. Bursts
    are grouped for 20 ms of quiet (at most 300 ms)."""
    from watchfiles import DefaultFilter, awatch

    async for changes in awatch(folder, watch_filter=DefaultFilter(), debounce=300, step=20,
                                stop_event=stop, recursive=True):
        yield {Path(p) for _, p in changes}


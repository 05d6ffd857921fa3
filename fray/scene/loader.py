"""Find, import and call scene description modules, turning every failure into a
`SceneError` that names the file and line, so the CLI can print one clear message."""

from __future__ import annotations

import ast
import importlib.util
import inspect
import os
import sys
import traceback
from pathlib import Path

from .scene import Scene

__all__ = ["SceneError", "scenes_dir", "find_scene", "list_scenes", "load_scene", "parse_sets"]


class SceneError(ValueError):
    """A scene module could not be found, imported or run."""


def scenes_dir() -> Path:
    """The bundled scenes: $FRAY_SCENES, else the `scenes/` folder beside the package."""
    env = os.environ.get("FRAY_SCENES")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2] / "scenes"


def find_scene(spec: str) -> Path:
    """A path to a .py file, or the name of a bundled scene."""
    p = Path(spec)
    if p.suffix == ".py" or os.sep in spec or "/" in spec:
        if not p.is_file():
            raise SceneError(f"scene file not found: {spec}")
        return p
    cand = scenes_dir() / f"{spec}.py"
    if cand.is_file():
        return cand
    names = ", ".join(n for n, _ in list_scenes()) or "none"
    raise SceneError(f"no scene named {spec!r} (bundled scenes: {names})")


def list_scenes(entry: str = "scene"):
    """(name, first docstring line) of each bundled module defining `entry()` (scene, or
    image for `fray image` modules), sorted by name."""
    out = []
    d = scenes_dir()
    if not d.is_dir():
        return out
    for f in sorted(d.glob("*.py")):
        if f.name.startswith("_"):
            continue
        try:
            tree = ast.parse(f.read_text(encoding="utf-8"))
            if not any(isinstance(n, ast.FunctionDef) and n.name == entry for n in tree.body):
                continue
            doc = ast.get_docstring(tree) or ""
        except SyntaxError:
            doc = "(syntax error)"
        out.append((f.stem, doc.strip().splitlines()[0] if doc.strip() else ""))
    return out


def _where(exc: BaseException, path: Path) -> str:
    """file:line of the innermost frame inside the scene file (or the last frame)."""
    frames = traceback.extract_tb(exc.__traceback__)
    target = str(path.resolve())
    inside = [f for f in frames if str(Path(f.filename).resolve()) == target]
    f = (inside or frames or [None])[-1]
    if f is None:
        return str(path)
    return f"{f.filename}:{f.lineno}"


def _import(path: Path):
    name = f"fray_scene_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise SceneError(f"cannot import scene file {path}")
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as e:
        raise SceneError(f"{e.filename}:{e.lineno}: syntax error: {e.msg}") from None
    except Exception as e:
        raise SceneError(f"{_where(e, path)}: error while importing the scene: "
                         f"{type(e).__name__}: {e}") from None
    return module


def parse_sets(items) -> dict:
    """`key=value` strings -> dict; values are Python literals when they parse as one."""
    params = {}
    for item in items or ():
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise SceneError(f"--set expects key=value with a Python name as key, got {item!r}")
        try:
            params[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            params[key] = raw
    return params


def load_scene(spec: str, params: dict | None = None, entry: str = "scene"):
    """Import the scene module named by `spec` and call its `scene(**params)`."""
    path = find_scene(spec)
    module = _import(path)
    fn = getattr(module, entry, None)
    if not callable(fn):
        raise SceneError(f"{path}: defines no {entry}() function")
    params = params or {}
    sig = inspect.signature(fn)
    accepts_any = any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())
    if not accepts_any:
        unknown = [k for k in params if k not in sig.parameters]
        if unknown:
            known = ", ".join(sig.parameters) or "none"
            raise SceneError(f"{path}: {entry}() has no parameter {unknown[0]!r} "
                             f"(its parameters: {known})")
    try:
        result = fn(**params)
    except Exception as e:
        raise SceneError(f"{_where(e, path)}: error in {entry}(): {type(e).__name__}: {e}") \
            from None
    if entry == "scene" and not isinstance(result, Scene):
        raise SceneError(f"{path}: scene() returned {type(result).__name__}, "
                         "expected a fray.Scene")
    sys.modules.pop(module.__name__, None)
    return result, path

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

__all__ = ["MAX_SET_LENGTH", "SceneError", "scenes_dir", "find_scene", "list_scenes",
           "load_scene", "parse_sets", "where"]

# The longest --set value accepted: enough for any list a scene takes on the command line;
# far longer ones are a mistake, and deeply nested ones would overflow Python's parser.
MAX_SET_LENGTH = 10_000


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


def _is_utf8(name: str) -> bool:
    """False for a file name whose bytes are not UTF-8 (Python keeps them as surrogates)."""
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def list_scenes(entry: str = "scene"):
    """(name, first docstring line) of each bundled module defining `entry()` (scene, or
    image for `fray image` modules), sorted by name; modules that cannot be parsed are
    listed with a note, so that the user sees them."""
    out = []
    d = scenes_dir()
    if not d.is_dir():
        return out
    for f in sorted(d.glob("*.py")):
        if f.name.startswith("_"):
            continue
        if not f.is_file() or not f.stem.isprintable() or not _is_utf8(f.stem):
            continue  # a folder, or a name that cannot be shown or typed
        try:
            tree = ast.parse(f.read_text(encoding="utf-8"))
            if not any(isinstance(n, ast.FunctionDef) and n.name == entry for n in tree.body):
                continue
            doc = ast.get_docstring(tree) or ""
        except (SyntaxError, ValueError):  # ValueError: UnicodeDecodeError, NUL bytes
            doc = "(cannot be parsed)"
        except OSError as e:
            doc = f"(cannot be read: {e.strerror or e})"
        out.append((f.stem, doc.strip().splitlines()[0] if doc.strip() else ""))
    return out


def where(exc: BaseException, path: Path) -> str:
    """file:line of the innermost frame inside the scene file, else the file itself."""
    frames = traceback.extract_tb(exc.__traceback__)
    target = str(path.resolve())
    inside = [f for f in frames if str(Path(f.filename).resolve()) == target]
    if not inside:
        return str(path)
    return f"{inside[-1].filename}:{inside[-1].lineno}"


def _import(path: Path):
    name = f"fray_scene_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise SceneError(f"cannot import scene file {path}")
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as e:
        loc = f"{e.filename or path}:{e.lineno}" if e.lineno else str(e.filename or path)
        raise SceneError(f"{loc}: syntax error: {e.msg}") from None
    except SystemExit as e:
        raise SceneError(f"{where(e, path)}: the scene called sys.exit({e.code!r}) while "
                         "being imported") from None
    except Exception as e:
        raise SceneError(f"{where(e, path)}: error while importing the scene: "
                         f"{type(e).__name__}: {e}") from None
    return module


def parse_sets(items) -> dict:
    """`key=value` strings -> dict; values are Python literals when they parse as one."""
    params = {}
    for item in items or ():
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            shown = item if len(item) <= 60 else item[:60] + "..."
            raise SceneError(f"--set expects key=value with a Python name as key, got {shown!r}")
        if len(raw) > MAX_SET_LENGTH:
            raise SceneError(f"--set {key}: the value is {len(raw)} characters long "
                             f"(at most {MAX_SET_LENGTH})")
        try:
            params[key] = ast.literal_eval(raw)
        except (SyntaxError, ValueError, TypeError, MemoryError, RecursionError) as e:
            if "digits" in str(e):  # an integer past Python's int-from-text limit
                raise SceneError(f"--set {key}: {e}") from None
            params[key] = raw  # not a Python literal: the text itself
    return params


def load_scene(spec: str, params: dict | None = None, entry: str = "scene", t=None,
               frame=None):
    """Import the scene module named by `spec` and call its `scene(**params)`; an
    animation's time `t` (seconds) and `frame` number go to the parameters of those
    names where `scene()` has them (explicit `params` win)."""
    path = find_scene(spec)
    module = _import(path)
    fn = getattr(module, entry, None)
    if not callable(fn):
        raise SceneError(f"{path}: defines no {entry}() function")
    params = params or {}
    sig = inspect.signature(fn)
    timing = {k: v for k, v in (("t", t), ("frame", frame))
              if v is not None and k in sig.parameters}
    params = {**timing, **params}
    accepts_any = any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())
    if not accepts_any:
        unknown = [k for k in params if k not in sig.parameters]
        if unknown:
            known = ", ".join(sig.parameters) or "none"
            raise SceneError(f"{path}: {entry}() has no parameter {unknown[0]!r} "
                             f"(its parameters: {known})")
    try:
        result = fn(**params)
    except SystemExit as e:
        raise SceneError(f"{where(e, path)}: {entry}() called sys.exit({e.code!r})") from None
    except Exception as e:
        raise SceneError(f"{where(e, path)}: error in {entry}(): {type(e).__name__}: {e}") \
            from None
    if entry == "scene" and not isinstance(result, Scene):
        raise SceneError(f"{path}: scene() returned {type(result).__name__}, "
                         "expected a fray.Scene")
    sys.modules.pop(module.__name__, None)
    return result, path

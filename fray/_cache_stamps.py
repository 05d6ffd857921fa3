"""numba cache stamps for fray's kernels that follow their imports across files.

numba keeps a cached kernel while its own source file is unchanged (a digest of that
file alone), yet the kernel's machine code also holds what it calls, inlines or freezes
from other modules: kernels it calls, `inline="always"` helpers, module constants. After
a `git pull` that changes only such a module, numba would load the stale code. A kernel
of a fray module is stamped here with the content digest of its module and of every
fray module that module imports, transitively (read from the import statements, so
`from .layout import MAT_ALBEDO` counts as well as a called function). Digests and
imports are kept under NUMBA_CACHE_DIR/fray-sources, reused while a file's
(mtime, size) stay the same, so a process reads no source it did not change.
See docs/architecture.md, "Process start-up".
"""

import ast
import functools
import hashlib
import os
import pickle
import sys

from numba.core import caching, config

from .io.atomic import atomic_write

_ROOT = os.path.dirname(os.path.abspath(__file__))  # fray's package folder
_PACKAGE = __name__.rpartition(".")[0]  # "fray"
_FORMAT = 1  # of the file under fray-sources


def _candidates(module):
    """The files (relative to _ROOT) that may hold fray module ``module``."""
    parts = module.split(".")[1:]
    if not parts:
        return ("__init__.py",)
    rel = os.path.join(*parts)
    return (rel + ".py", os.path.join(rel, "__init__.py"))


def _is_module_file(module):
    return any(os.path.isfile(os.path.join(_ROOT, rel)) for rel in _candidates(module))


def _fray_imports(source, module, is_package):
    """The fray modules that ``source`` (of ``module``) imports anywhere in its body."""
    try:
        tree = ast.parse(source)
    except SyntaxError:  # its import fails, and numba compiles nothing from it
        return ()
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)  # and each name that is a submodule:
            found.update(f"{target}.{alias.name}" for alias in node.names)
    return tuple(sorted(
        name for name in found
        if (name == _PACKAGE or name.startswith(_PACKAGE + ".")) and _is_module_file(name)
    ))


class _Sources:
    """Each fray module's digest and fray imports: read once per process, and kept in a
    file of the cache folder while the source's (mtime, size) stay the same."""

    def __init__(self):
        self._known = None  # relative path -> (mtime_ns, size, digest, imports)
        self._read = {}  # the entries of _known this process read from the sources
        self._checked = {}  # module -> (digest, imports), None where it has no file
        self._stamps = {}  # module -> stamp

    def _file(self):
        """Under NUMBA_CACHE_DIR, else in fray's __pycache__, with numba's entries."""
        if not config.CACHE_DIR:
            return os.path.join(_ROOT, "__pycache__", f"fray-sources-{_FORMAT}.pkl")
        name = hashlib.sha256(f"{_ROOT}\0{_FORMAT}".encode()).hexdigest()[:24] + ".pkl"
        return os.path.join(config.CACHE_DIR, "fray-sources", name)

    def _load(self):
        path = self._file()
        try:
            with open(path, "rb") as f:
                return pickle.load(f)
        except Exception:  # none yet, no cache folder, or unreadable: read the sources
            return {}

    def _save(self):
        """Add the entries read to the file, as other processes left it meanwhile."""
        path = self._file()
        if not self._read:
            return
        known = {**self._load(), **self._read}
        self._read = {}
        try:  # written whole, then renamed: a reader never sees part of it
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with atomic_write(path) as temp, open(temp, "wb") as f:
                pickle.dump(known, f)
        except Exception:  # unwritable: the next process reads the sources again
            pass

    def _entry(self, module):
        if module in self._checked:
            return self._checked[module]
        if self._known is None:
            self._known = self._load()
        entry = None
        for rel in _candidates(module):
            path = os.path.join(_ROOT, rel)
            try:
                st = os.stat(path)
                known = self._known.get(rel)
                if known is not None and known[:2] == (st.st_mtime_ns, st.st_size):
                    entry = known[2:]
                else:  # stat first: what is read is at least as new as the stat kept
                    with open(path, "rb") as f:
                        source = f.read()
                    is_package = rel.endswith("__init__.py")
                    entry = (hashlib.sha256(source).digest(),
                             _fray_imports(source, module, is_package))
                    self._known[rel] = self._read[rel] = (st.st_mtime_ns, st.st_size, *entry)
                break
            except OSError:
                continue
        self._checked[module] = entry
        return entry

    def stamp(self, module):
        """A digest of ``module``'s source and of every fray module it imports, however
        indirectly."""
        stamp = self._stamps.get(module)
        if stamp is None:
            digests, todo = {}, [module]
            while todo:
                name = todo.pop()
                if name not in digests:
                    entry = self._entry(name)
                    digests[name] = entry[0] if entry else b"absent"
                    todo.extend(entry[1] if entry else ())
            hasher = hashlib.sha256()
            for name in sorted(digests):
                hasher.update(name.encode() + b"\0" + digests[name])
            stamp = self._stamps[module] = hasher.digest()
            self._save()
        return stamp


_SOURCES = _Sources()


@functools.cache
def _module_of(py_file):
    """fray's module name for a file under _ROOT (whatever name it was imported as)."""
    rel = os.path.relpath(os.path.abspath(py_file), _ROOT)
    parts = os.path.splitext(rel)[0].split(os.sep)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([_PACKAGE, *parts])


class _FrayStamp:
    """A locator's source stamp for a function of a fray module: `_Sources.stamp`."""

    def get_source_stamp(self):
        if getattr(sys, "frozen", False):
            return super().get_source_stamp()
        return _SOURCES.stamp(_module_of(self._py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        if not os.path.abspath(py_file).startswith(_ROOT + os.sep):
            return None
        return super().from_function(py_func, py_file)


class FrayCacheDirLocator(_FrayStamp, caching.UserProvidedCacheLocator):
    """numba's NUMBA_CACHE_DIR locator, for fray's modules, with fray's stamp."""


class FrayInTreeLocator(_FrayStamp, caching.InTreeCacheLocator):
    """numba's __pycache__ locator (NUMBA_CACHE_DIR empty), for fray's modules, with
    fray's stamp."""


def register():
    """Put fray's locators before numba's own, for every cache made from now on."""
    mine = [FrayCacheDirLocator, FrayInTreeLocator]
    others = [c for c in caching.CacheImpl._locator_classes if c not in mine]
    caching.CacheImpl._locator_classes = mine + others

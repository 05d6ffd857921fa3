"""fray's dataclass methods compiled once per cache folder, not once per process.

`dataclasses` writes each method it generates (``__init__``, ``__repr__``, ``__eq__``,
``__hash__``, a frozen class's ``__setattr__`` ...) as source text and compiles it in
every process: 117 compiles, ~16 ms of the 18-23 ms of CPU that the 24 dataclasses a
render imports cost (measured on the warm 8x6 screw). For fray's own classes the compiled code
comes from a file under NUMBA_CACHE_DIR instead, keyed by the exact text (a changed
class has new text, compiled and added), one file per bytecode format. Other modules'
dataclasses compile as before. See docs/architecture.md, "Process start-up".
"""

import atexit
import builtins
import dataclasses
import importlib.util
import marshal
import os
import types

_FORMAT = 1  # of the file's contents
_MOST = 2000  # texts kept in the file (fray has ~150)


class _CompiledMethods:
    """The code objects of generated methods, by their source text, and a file of them."""

    def __init__(self, path):
        self._path = path
        self._codes = None  # source text -> code, read at the first fray class
        self._used = set()  # the texts this process executed
        self._added = False
        self.compiled = 0  # texts this process compiled (tests)

    def _known(self):
        if self._codes is None:
            self._codes = {}
            try:
                with open(self._path, "rb") as f:
                    form, codes = marshal.load(f)
                if form == _FORMAT and isinstance(codes, dict) and all(
                        isinstance(k, str) and isinstance(v, types.CodeType)
                        for k, v in codes.items()):
                    self._codes = codes
            except Exception:  # missing, or written by something else: compile afresh
                pass
        return self._codes

    def exec(self, source, globals=None, locals=None, /):
        """`exec` as `dataclasses` calls it, with fray's texts compiled from the file."""
        if not (isinstance(source, str) and isinstance(globals, dict)
                and str(globals.get("__name__", "")).startswith("fray.")):
            return builtins.exec(source, globals, locals)
        codes = self._known()
        self._used.add(source)
        code = codes.get(source)
        if code is None:
            # dont_inherit: compiled as `dataclasses` compiles it, without this module's
            # own compiler flags
            code = codes[source] = compile(source, "<string>", "exec", dont_inherit=True)
            self.compiled += 1
            if not self._added:
                self._added = True
                atexit.register(self.save)
        return builtins.exec(code, globals, locals)

    def save(self):
        """Write the file whole, then rename it: a reader sees the old or the new one.
        Past _MOST texts (old versions of edited classes pile up) only this process's
        are kept."""
        from .io.atomic import atomic_write

        if len(self._codes) > _MOST:
            self._codes = {text: self._codes[text] for text in self._used}
        try:
            os.makedirs(os.path.dirname(self._path), exist_ok=True)
            with atomic_write(self._path) as temp, open(temp, "wb") as f:
                marshal.dump((_FORMAT, self._codes), f)
        except Exception:  # an unwritable cache folder: the next process compiles again
            pass


def install():
    """From `import fray`, before its first dataclass: where NUMBA_CACHE_DIR is set."""
    folder = os.environ.get("NUMBA_CACHE_DIR", "")
    if not folder or "exec" in vars(dataclasses):
        return
    name = importlib.util.MAGIC_NUMBER.hex() + ".marshal"  # marshal's format follows it
    dataclasses.exec = _CompiledMethods(os.path.join(folder, "fray-dataclasses", name)).exec

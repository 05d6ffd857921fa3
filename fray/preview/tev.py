"""Passes streamed to the tev viewer over its TCP protocol (tevclient, tev's own
client: pure Python, numpy only). Each pass replaces the image's pixels in place; a
low-resolution pass is blown up to the full size, so tev's view does not jump."""

from __future__ import annotations

import sys

import numpy as np

from .passes import upscale

__all__ = ["DEFAULT", "Tev", "parse_address"]

DEFAULT = "127.0.0.1:14158"  # tev's own default


def parse_address(text: str) -> tuple[str, int]:
    """'HOST:PORT', ':PORT', 'HOST' or '[::1]:PORT' -> (host, port); ValueError if bad."""
    text = text.strip() or DEFAULT
    if text.startswith("["):
        host, _, rest = text[1:].partition("]")
        port = rest.lstrip(":") or "14158"
    else:
        host, sep, port = text.rpartition(":")
        if not sep:
            host, port = port, "14158"
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"tev address {text!r}: the port must be a number") from None
    if not 0 < number < 65536:
        raise ValueError(f"tev address {text!r}: port out of range")
    return host or "127.0.0.1", number


class Tev:
    """A connection to tev; `show(name, image, width, height)` sends one pass as R, G,
    B, A. A lost connection is reported once and tried again at the next pass."""

    def __init__(self, host: str, port: int):
        import tevclient

        self.host, self.port = host, port
        self._ipc_type = tevclient.Ipc
        self._ipc = None
        self._size: dict[str, tuple[int, int]] = {}
        self._warned = False
        self._connect()

    def _connect(self):
        ipc = self._ipc_type(self.host, self.port)
        ipc.__enter__()  # connects; OSError if tev is not listening
        self._ipc = ipc
        self._size.clear()

    def show(self, name: str, image, width: int, height: int):
        rgba = np.concatenate([image.beauty, image.alpha[..., None]], axis=-1)
        rgba = upscale(rgba, width, height)
        try:
            if self._ipc is None:
                self._connect()
            if self._size.get(name) != (width, height):
                self._ipc.create_image(name, width, height, ["R", "G", "B", "A"],
                                       grab_focus=True)
                self._size[name] = (width, height)
            self._ipc.update_image(name, rgba, ["R", "G", "B", "A"])
            self._warned = False
        except OSError as e:
            self.close()
            if not self._warned:
                print(f"fray preview: tev at {self.host}:{self.port}: {e}", file=sys.stderr)
                self._warned = True

    def close(self):
        if self._ipc is not None:
            try:
                self._ipc.__exit__(None, None, None)
            except OSError:
                pass
            self._ipc = None

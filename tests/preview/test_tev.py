"""--tev: the passes as tev's TCP packets, read by a fake tev that decodes them by the
protocol's layout (tev's Ipc.cpp), independently of the client that wrote them."""

import socket
import struct
import threading

import numpy as np
import pytest

import fray
from fray.preview.passes import render_passes
from fray.preview.tev import Tev, parse_address
from fray.scene.loader import load_scene


class FakeTev:
    """Accepts one connection and decodes CreateImage (4) and UpdateImage v3 (6)."""

    def __init__(self):
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.images: dict[str, np.ndarray] = {}
        self.packets: list[tuple] = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        conn, _ = self.server.accept()
        with conn:
            data = b""
            while chunk := conn.recv(1 << 16):
                data += chunk
        while data:
            (length,) = struct.unpack_from("<I", data)
            self._packet(memoryview(data)[4:length])
            data = data[length:]

    @staticmethod
    def _string(buf, at):
        end = bytes(buf[at:]).index(b"\0")
        return bytes(buf[at:at + end]).decode(), at + end + 1

    def _packet(self, buf):
        kind, grab = buf[0], buf[1]
        name, at = self._string(buf, 2)
        if kind == 4:
            w, h, n = struct.unpack_from("<iii", buf, at)
            self.images[name] = np.zeros((h, w, n), np.float32)
            self.packets.append(("create", name, w, h, n, bool(grab)))
        elif kind == 6:
            (n,) = struct.unpack_from("<i", buf, at)
            at += 4
            channels = []
            for _ in range(n):
                c, at = self._string(buf, at)
                channels.append(c)
            x, y, w, h = struct.unpack_from("<iiii", buf, at)
            at += 16
            offsets = struct.unpack_from(f"<{n}q", buf, at)
            strides = struct.unpack_from(f"<{n}q", buf, at + 8 * n)
            pixels = np.frombuffer(bytes(buf[at + 16 * n:]), "<f4")
            for i in range(n):
                plane = pixels[offsets[i]::strides[i]][:w * h].reshape(h, w)
                self.images[name][y:y + h, x:x + w, i] = plane
            self.packets.append(("update", name, channels, x, y, w, h))


def test_passes_arrive_in_tev(scene_file):
    fake = FakeTev()
    scene, _ = load_scene(str(scene_file))
    tev = Tev("127.0.0.1", fake.port)
    shown = []
    for _, img in render_passes(scene, 160, 20, 2):  # wider than tev's 128-pixel tiles
        tev.show("ball", img, 160, 20)
        shown.append(img)
    tev.close()
    fake.thread.join(10)
    creates = [p for p in fake.packets if p[0] == "create"]
    assert creates == [("create", "ball", 160, 20, 4, True)]  # one image, updated in place
    updates = [p for p in fake.packets if p[0] == "update"]
    assert {p[2] == ["R", "G", "B", "A"] for p in updates} == {True}
    assert len(updates) == 3 * 2  # three passes, two tiles each
    final = shown[-1]
    assert np.array_equal(fake.images["ball"][..., :3], final.beauty)
    assert np.array_equal(fake.images["ball"][..., 3], final.alpha)
    direct = fray.render(scene, 160, 20, spp=2).beauty
    assert np.array_equal(fake.images["ball"][..., :3], direct)


def test_tev_address():
    assert parse_address("") == ("127.0.0.1", 14158)
    assert parse_address("host:99") == ("host", 99)
    assert parse_address("[::1]:7") == ("::1", 7)
    assert parse_address("somehost") == ("somehost", 14158)
    with pytest.raises(ValueError, match="port"):
        parse_address("h:x")


def test_unreachable_tev_is_one_line(capsys):
    from fray.cli import main

    free = socket.create_server(("127.0.0.1", 0))
    port = free.getsockname()[1]
    free.close()
    assert main(["preview", "showcase", "--tev", f"127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fray: error: preview: --tev: cannot reach tev") and \
        err.count("\n") == 1

"""A tiny scene file for the preview tests, and a way to talk to a running server."""

import asyncio
import json
import struct

import aiohttp
import pytest

# A ball whose colour literal the tests edit in place (same length, so the edit would be
# hidden by a stale .pyc if the reloader did not drop it).
SCENE = '''"""A coloured ball for the preview tests."""
import fray
from fray.geometry.primitives import sphere


def scene(size=0.8, ground=(0.5, 0.5, 0.5), label="ball", steps=3, shiny=False, centre=None):
    ball = fray.obj(sphere((0, 0, 0), size, segments=12, rings=6), fray.matte((0.8, 0.1, 0.1)))
    return fray.Scene(camera=fray.look_at((0, 0, 4), (0, 0, 0), fov=40), objects=[ball],
                      lights=[fray.point_light((2, 3, 4), intensity=20.0)],
                      background=(0.1, 0.2, 0.3), ambient=ground)
'''

RED, GREEN = "(0.8, 0.1, 0.1)", "(0.1, 0.8, 0.1)"


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "ball.py"
    path.write_text(SCENE)
    return path


def save(path, text):
    """Save as editors do: write a temporary file, then rename it over the old one."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def decode(data: bytes):
    """(header, image bytes) of a frame message."""
    n = struct.unpack("<I", data[:4])[0]
    return json.loads(data[4:4 + n]), data[4 + n:]


async def messages(url, until, timeout=60.0, send=None):
    """Messages from the page's socket (dicts; frames as (header, bytes)) until `until`
    of the list so far is true; `send(ws)` runs once after connecting."""
    got = []
    async with aiohttp.ClientSession() as s, s.ws_connect(url) as ws:
        if send is not None:
            await send(ws)
        async with asyncio.timeout(timeout):
            async for m in ws:
                got.append(json.loads(m.data) if m.type == aiohttp.WSMsgType.TEXT
                           else decode(m.data))
                if until(got):
                    return got
    return got


def finals(got):
    return [m for m in got if isinstance(m, tuple) and m[0]["final"]]

"""Live preview latency: from a save of the scene file to the first new pixels.

Copies the showcase into a temporary folder, serves it with `fray preview`'s server at
640x480 (final pass 4 spp), waits for the first final image (the warm-up: kernels
loaded, module imported), then saves a changed colour REPEATS times, each time waiting
for that render's final image before the next save. A save is written as editors do
(temporary file, rename). "First new pixels" is when the first frame of the new render
(the quarter-size JPEG pass) arrives on the page's WebSocket; the page draws it a few
milliseconds later. Prints each latency, their median, and the server's breakdown.

Run: ``.venv/bin/python bench/preview.py [REPEATS]`` (about 1 minute warm).
"""

from __future__ import annotations

import asyncio
import json
import os
import shutil
import statistics
import struct
import sys
import tempfile
import time
from pathlib import Path

import aiohttp

from fray.preview.server import Background, Preview
from fray.preview.source import SceneSource
from fray.scene.loader import find_scene

COLOURS = ("(0.85, 0.3, 0.15)", "(0.15, 0.3, 0.85)")  # the cone's, and a same-length edit


def _save(path: Path, text: str) -> float:
    tmp = path.with_name(f".{path.name}.swp")
    tmp.write_text(text)
    t = time.perf_counter()
    tmp.replace(path)
    return t


async def _next_frame(ws, generation, final):
    """The header of the first frame (the final one if `final`) of a newer render."""
    async for m in ws:
        if m.type != aiohttp.WSMsgType.BINARY:
            continue
        n = struct.unpack("<I", m.data[:4])[0]
        header = json.loads(m.data[4:4 + n])
        if header["generation"] > generation and (header["final"] or not final):
            return time.perf_counter(), header
    raise RuntimeError("the socket closed")


async def _measure(url, path, repeats):
    text = path.read_text()
    assert COLOURS[0] in text
    rows = []
    async with aiohttp.ClientSession() as s, s.ws_connect(url + "ws", max_msg_size=0) as ws:
        _, header = await _next_frame(ws, 0, final=True)
        generation = header["generation"]
        for i in range(repeats):
            text = text.replace(COLOURS[i % 2], COLOURS[(i + 1) % 2])
            saved = _save(path, text)
            arrived, first = await _next_frame(ws, generation, final=False)
            rows.append((arrived - saved, first))
            _, last = await _next_frame(ws, first["generation"] - 1, final=True)
            generation = last["generation"]
    return rows


def main(repeats: int = 10):
    folder = Path(tempfile.mkdtemp(prefix="fray-bench-preview-"))
    try:
        path = folder / "showcase.py"
        shutil.copy(find_scene("showcase"), path)
        preview = Preview(SceneSource(str(path)), 640, 480, 4)
        cpu0, wall0 = os.times(), time.perf_counter()
        with Background(preview) as url:
            rows = asyncio.run(_measure(url, path, repeats))
        cpu1, wall1 = os.times(), time.perf_counter()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    print("save -> first new pixels (quarter-size pass on the socket), showcase 640x480:")
    for latency, h in rows:
        print(f"  {latency * 1000:7.1f} ms   (from the watcher's event: "
              f"{h['since_change_s'] * 1000:6.1f} ms = load {h['load_s'] * 1000:5.1f} + "
              f"render {h['render_s'] * 1000:5.1f} + encode {h['encode_s'] * 1000:4.1f})")
    latencies = [r[0] for r in rows]
    print(f"median {statistics.median(latencies) * 1000:.1f} ms, "
          f"best {min(latencies) * 1000:.1f} ms, worst {max(latencies) * 1000:.1f} ms "
          f"over {len(rows)} saves")
    cpu = (cpu1.user - cpu0.user) + (cpu1.system - cpu0.system)
    print(f"whole run: {wall1 - wall0:.1f} s wall, {cpu:.1f} s CPU (user+sys), "
          f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10)

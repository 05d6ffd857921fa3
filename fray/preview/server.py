"""`fray preview`'s web server: one page, one WebSocket, the last final image.

The page gets every pass over the WebSocket as one binary message (a 4-byte header
length, a JSON header, the JPEG or PNG), scene errors and the scene's parameters as JSON
text. Renders run one at a time on a worker thread; a save or a changed parameter
cancels the running one (between bands) and starts again. Nothing is read from disk
but the scene itself: the only routes are the page, the socket and the final image.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import secrets
import struct
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from importlib import resources

from aiohttp import WSMsgType, web

from ..scene.loader import SceneError, parse_sets, where
from .encode import exr_bytes, jpeg_bytes, png_bytes
from .passes import Cancelled, render_passes
from .source import SceneSource, watch

__all__ = ["Background", "LOOPBACK", "Preview", "access_token", "make_app", "serve"]

LOOPBACK = ("127.0.0.1", "localhost", "::1")

_PAGE = resources.files(__package__).joinpath("page.html").read_text(encoding="utf-8")


def _one_line(text) -> str:
    from ..cli.common import one_line

    return one_line(text)


@dataclass
class Job:
    """One render of the scene: its generation, parameters and when it was asked for."""

    generation: int
    params: dict
    changed: tuple = ()
    asked: float = field(default_factory=time.perf_counter)
    cancel: threading.Event = field(default_factory=threading.Event)
    started: bool = False


class Preview:
    """The render loop behind the page: which scene, its parameters, the clients, the
    last frame and error (sent to a page that connects later)."""

    def __init__(self, source: SceneSource, width=640, height=480, spp=4, sets=None,
                 seed=0, integrator=None, tev=None, quality=90):
        self.source = source
        self.width, self.height, self.spp = width, height, spp
        self.seed, self.integrator, self.quality = seed, integrator, quality
        self.overrides: dict = dict(sets or {})
        self.tev = tev
        self.clients: set[web.WebSocketResponse] = set()
        self.frame: bytes | None = None  # the last frame message sent
        self.error: str | None = None
        self.final: dict[str, bytes] = {}  # "png", "exr" of the last final pass
        self.generation = 0
        self.job: Job | None = None
        self.loop: asyncio.AbstractEventLoop | None = None
        self._send = asyncio.Lock()
        self._worker = ThreadPoolExecutor(1, thread_name_prefix="fray-preview")

    # -- in the event loop -------------------------------------------------------------
    def restart(self, changed=()):
        """Cancel the running render (at its next band) and queue a new one."""
        changed = set(changed)
        if self.job is not None:
            self.job.cancel.set()
            if not self.job.started:  # its changed files still need their .pyc dropped
                changed |= set(self.job.changed)
        self.generation += 1
        self.job = Job(self.generation, dict(self.overrides), tuple(changed))
        self.loop.run_in_executor(self._worker, self._run, self.job)

    def params_message(self) -> str:
        shown = {k: repr(v) for k, v in self.overrides.items()}
        return json.dumps({"type": "params", "scene": self.source.path.name,
                           "params": [dict(p.as_dict(), value=shown.get(p.name, p.default))
                                      for p in self.source.parameters()]})

    def set_param(self, name: str, text: str):
        """A control changed: `name` = `text` (a Python literal, as in --set); re-render.
        A name scene() does not have is refused here, so it cannot stay in the overrides
        and fail every later render."""
        known = [p.name for p in self.source.parameters()]
        try:
            if name not in known:
                raise SceneError(f"{self.source.path}: scene() has no parameter {name!r} "
                                 f"(its parameters: {', '.join(known) or 'none'})")
            self.overrides.update(parse_sets([f"{name}={text}"]))
        except SceneError as e:
            self._post(json.dumps({"type": "error", "message": _one_line(e)}))
            return
        self.restart()

    async def broadcast(self, message):
        """Send to every page in order (a lock: a frame never overtakes an older one)."""
        async with self._send:
            for ws in list(self.clients):
                try:
                    if isinstance(message, bytes):
                        await ws.send_bytes(message)
                    else:
                        await ws.send_str(message)
                except (ConnectionError, RuntimeError):
                    self.clients.discard(ws)

    def _remember(self, message):
        if isinstance(message, bytes):
            self.frame = message
        else:
            kind = json.loads(message)["type"]
            if kind == "error":
                self.error = message
            elif kind == "ok":
                self.error = None
        return self.broadcast(message)

    def _post(self, message):
        """From the worker thread: remember and broadcast `message` in the loop."""
        self.loop.call_soon_threadsafe(lambda: self.loop.create_task(self._remember(message)))

    # -- on the worker thread ----------------------------------------------------------
    def _run(self, job: Job):
        job.started = True
        if job.cancel.is_set():
            return
        t0 = time.perf_counter()
        try:
            scene, path = self.source.load(job.params, job.changed)
        except SceneError as e:
            self._post(json.dumps({"type": "error", "message": _one_line(e)}))
            return
        load_s = time.perf_counter() - t0
        self._post(self.params_message())
        try:
            for p, img in render_passes(scene, self.width, self.height, self.spp,
                                        cancel=job.cancel, seed=self.seed,
                                        integrator=self.integrator, scene_path=str(path)):
                self._frame(job, p, img, load_s)
        except Cancelled:
            return
        except Exception as e:  # raised by the scene's code during the render
            self._post(json.dumps({"type": "error", "message": _one_line(
                f"{where(e, path)}: {type(e).__name__}: {e}")}))

    def _frame(self, job, p, img, load_s):
        t0 = time.perf_counter()
        data = png_bytes(img) if p.final else jpeg_bytes(img.beauty, self.quality)
        if p.final:
            self.final = {"png": data, "exr": exr_bytes(img)}
        header = {
            "type": "frame", "generation": job.generation, "pass": p.index + 1,
            "passes": p.count, "final": p.final, "quick": p.quick, "width": p.width,
            "height": p.height,
            "full_width": self.width, "full_height": self.height, "spp": p.spp,
            "format": "png" if p.final else "jpeg", "load_s": round(load_s, 4),
            "render_s": img.metadata["render_time"],
            "encode_s": round(time.perf_counter() - t0, 4),
            "since_change_s": round(time.perf_counter() - job.asked, 4),
            "nan_rays": img.stats.nan_rays, "step_limit": img.stats.step_limit,
            "bytes": len(data),
        }
        if job.cancel.is_set():
            raise Cancelled()
        head = json.dumps(header).encode()
        if p.index == 0:
            self._post(json.dumps({"type": "ok"}))
        self._post(struct.pack("<I", len(head)) + head + data)
        if self.tev is not None:
            self.tev.show(self.source.path.stem, img, self.width, self.height)

    # -- lifetime ---------------------------------------------------------------------
    async def follow(self, stop: asyncio.Event):
        """Render now, then again after every change under the scene's folder."""
        self.loop = asyncio.get_running_loop()
        self.restart()
        async for changed in watch(self.source.folder, stop):
            self.restart(changed)

    def close(self):
        if self.job is not None:
            self.job.cancel.set()
        self._worker.shutdown(wait=True, cancel_futures=True)


def _host_ok(request) -> bool:
    """On a loopback bind, only a loopback Host header: a web page whose name was made to
    resolve to 127.0.0.1 (DNS rebinding) is refused."""
    host = request.host.rsplit(":", 1)[0] if not request.host.startswith("[") \
        else request.host[1:request.host.find("]")]
    return host in LOOPBACK


def make_app(preview: Preview, token: str | None = None) -> web.Application:
    """The aiohttp app: GET / (the page), /ws (the socket), /image.png and /image.exr (the
    last final pass). With a `token`, every request must carry ?token=<it>; without one
    (a loopback bind), the Host header must be a loopback name."""

    @web.middleware
    async def guard(request, handler):
        if token is not None:
            given = request.query.get("token", "")
            if not hmac.compare_digest(given.encode(), token.encode()):
                raise web.HTTPForbidden(text="fray preview: this page needs its access token")
        elif not _host_ok(request):
            raise web.HTTPForbidden(text="fray preview: loopback only")
        origin = request.headers.get("Origin")
        if request.path == "/ws" and origin is not None and \
                origin.split("://", 1)[-1] != request.host:
            raise web.HTTPForbidden(text="fray preview: cross-origin socket refused")
        return await handler(request)

    async def page(_request):
        return web.Response(text=_PAGE, content_type="text/html",
                            headers={"Cache-Control": "no-store"})

    async def image(request):
        kind = request.match_info["kind"]
        data = preview.final.get(kind)
        if data is None:
            raise web.HTTPNotFound(text="no final image yet")
        mime = "image/png" if kind == "png" else "image/x-exr"
        name = f"{preview.source.path.stem}.{kind}"
        return web.Response(body=data, content_type=mime, headers={
            "Content-Disposition": f'attachment; filename="{name}"',
            "Cache-Control": "no-store"})

    async def socket(request):
        ws = web.WebSocketResponse(heartbeat=30, max_msg_size=1 << 16)
        await ws.prepare(request)
        async with preview._send:  # what a late page missed: params, last frame, error
            await ws.send_str(preview.params_message())
            if preview.frame is not None:
                await ws.send_bytes(preview.frame)
            if preview.error is not None:
                await ws.send_str(preview.error)
            preview.clients.add(ws)
        try:
            async for msg in ws:
                if msg.type != WSMsgType.TEXT:
                    continue
                try:
                    m = json.loads(msg.data)
                    if m.get("type") == "set":
                        preview.set_param(str(m["name"]), str(m["value"]))
                except (ValueError, KeyError, TypeError, AttributeError):
                    continue  # a malformed message: ignored
        finally:
            preview.clients.discard(ws)
        return ws

    app = web.Application(middlewares=[guard], client_max_size=1 << 16)
    app.router.add_get("/", page)
    app.router.add_get("/ws", socket)
    app.router.add_get(r"/image.{kind:png|exr}", image)
    return app


def access_token(host: str) -> str | None:
    """None for a loopback address; else a fresh random token the page must carry."""
    return None if host in LOOPBACK else secrets.token_urlsafe(18)


async def serve(preview: Preview, host="127.0.0.1", port=8000, token=None, ready=None,
                stop: asyncio.Event | None = None):
    """Serve until `stop` is set (or forever); `ready(url)` is called once listening."""
    stop = stop or asyncio.Event()
    runner = web.AppRunner(make_app(preview, token), access_log=None)
    await runner.setup()
    site = web.TCPSite(runner, host, port)
    await site.start()
    bound = runner.addresses[0][1]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{bound}/" + (f"?token={token}" if token else "")
    if ready is not None:
        ready(url)
    follower = asyncio.create_task(preview.follow(stop))
    try:
        await stop.wait()
    finally:
        stop.set()
        for ws in list(preview.clients):
            await ws.close()
        await runner.cleanup()
        follower.cancel()
        await asyncio.gather(follower, return_exceptions=True)
        await asyncio.get_running_loop().run_in_executor(None, preview.close)


class Background:
    """A preview server on its own thread and event loop (tests, the benchmark, a
    notebook): `with Background(preview) as url: ...`."""

    def __init__(self, preview: Preview, host="127.0.0.1", port=0, token=None):
        self.preview, self.host, self.port, self.token = preview, host, port, token
        self.url = None
        self._ready = threading.Event()
        self._stop: asyncio.Event | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread = threading.Thread(target=self._main, daemon=True)

    def _main(self):
        async def main():
            self._loop = asyncio.get_running_loop()
            self._stop = asyncio.Event()
            await serve(self.preview, self.host, self.port, self.token,
                        ready=self._set_url, stop=self._stop)
        asyncio.run(main())

    def _set_url(self, url):
        self.url = url
        self._ready.set()

    def __enter__(self) -> str:
        self._thread.start()
        if not self._ready.wait(30):
            raise RuntimeError("the preview server did not start")
        return self.url

    def __exit__(self, *exc):
        self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(30)

"""The preview server without a browser: what it serves, what it refuses, re-renders on
a changed parameter, and a scene error that keeps the last frame."""

import asyncio
import io

import aiohttp
import numpy as np
from conftest import finals, messages, save  # tests/preview/conftest.py
from PIL import Image as PILImage

import fray
from fray.io.png import to_srgb8
from fray.preview.server import Background, Preview
from fray.preview.source import SceneSource
from fray.scene.loader import load_scene


def _preview(path, **kw):
    return Preview(SceneSource(str(path)), 32, 24, 1, **kw)


async def _status(url, headers=None):
    async with aiohttp.ClientSession() as s, s.get(url, headers=headers) as r:
        return r.status


def test_serves_only_its_page_and_images(scene_file):
    with Background(_preview(scene_file)) as url:
        assert asyncio.run(_status(url)) == 200
        for path in ("page.html", "ball.py", f"..{scene_file}", "%2e%2e/pyproject.toml",
                     "fray/preview/page.html", "static/page.html", "image.jpg"):
            assert asyncio.run(_status(url + path)) == 404, path
        got = asyncio.run(messages(url + "ws", lambda g: finals(g)))
        assert asyncio.run(_status(url + "image.png")) == 200
        assert asyncio.run(_status(url + "image.exr")) == 200
    header, png = finals(got)[0]
    assert (header["width"], header["height"], header["format"]) == (32, 24, "png")


def test_loopback_refuses_foreign_host_and_origin(scene_file):
    with Background(_preview(scene_file)) as url:
        assert asyncio.run(_status(url, {"Host": "evil.example:80"})) == 403
        assert asyncio.run(_status(url + "ws", {"Origin": "http://evil.example"})) == 403


def test_token_is_required_when_given(scene_file):
    with Background(_preview(scene_file), token="s3cret") as url:
        assert url.endswith("/?token=s3cret")
        base = url.split("?")[0]
        assert asyncio.run(_status(base)) == 403
        assert asyncio.run(_status(base + "?token=wrong")) == 403
        assert asyncio.run(_status(base + "image.png")) == 403
        assert asyncio.run(_status(url)) == 200
        assert asyncio.run(_status(base + "ws?token=wrong")) == 403


def test_final_frame_is_the_render_and_a_parameter_re_renders(scene_file):
    async def set_size(ws):
        await ws.send_json({"type": "set", "name": "size", "value": "0.4"})

    with Background(_preview(scene_file)) as url:
        got = asyncio.run(messages(url + "ws", lambda g: len(finals(g)) >= 1))
        params = next(m for m in got if isinstance(m, dict) and m["type"] == "params")
        assert [p["name"] for p in params["params"]][:2] == ["size", "ground"]
        got = asyncio.run(messages(url + "ws", lambda g: any(
            m[0]["final"] and m[0]["generation"] >= 2 for m in finals(g)), send=set_size))
    for params, (_, png) in ((None, finals(got)[0]), ({"size": 0.4}, finals(got)[-1])):
        scene, _ = load_scene(str(scene_file), params)
        want = to_srgb8(fray.render(scene, 32, 24).beauty)
        shown = np.asarray(PILImage.open(io.BytesIO(png)).convert("RGB"))
        assert np.array_equal(shown, want)
    assert not np.array_equal(*(np.asarray(PILImage.open(io.BytesIO(m[1])))
                                for m in (finals(got)[0], finals(got)[-1])))


def test_scene_error_is_shown_and_the_last_frame_stays(scene_file):
    with Background(_preview(scene_file)) as url:
        first = asyncio.run(messages(url + "ws", lambda g: finals(g)))
        save(scene_file, scene_file.read_text().replace("def scene(", "def scene(:"))
        got = asyncio.run(messages(url + "ws", lambda g: any(
            isinstance(m, dict) and m["type"] == "error" for m in g)))
    error = next(m for m in got if isinstance(m, dict) and m["type"] == "error")["message"]
    assert f"{scene_file}:6: syntax error" in error and "\n" not in error
    frames = [m for m in got if isinstance(m, tuple)]  # a late page still gets the old one
    assert frames and frames[-1][1] == finals(first)[-1][1]


def test_a_bad_parameter_is_an_error_not_a_crash(scene_file):
    async def bad(ws):
        await ws.send_json({"type": "set", "name": "nope", "value": "1"})

    async def good(ws):
        await ws.send_json({"type": "set", "name": "size", "value": "0.5"})

    with Background(_preview(scene_file)) as url:
        got = asyncio.run(messages(url + "ws", lambda g: any(
            isinstance(m, dict) and m["type"] == "error" for m in g), send=bad))
        error = next(m for m in got if isinstance(m, dict) and m["type"] == "error")
        assert "no parameter 'nope'" in error["message"]
        got = asyncio.run(messages(url + "ws", lambda g: any(  # the next one still renders
            m[0]["generation"] >= 2 for m in finals(g)), send=good))


def test_nothing_final_before_a_render(scene_file):
    broken = scene_file.with_name("broken.py")
    broken.write_text("def scene(:\n")
    with Background(_preview(broken)) as url:
        got = asyncio.run(messages(url + "ws", lambda g: any(
            isinstance(m, dict) and m["type"] == "error" for m in g)))
        assert asyncio.run(_status(url + "image.png")) == 404
    assert not [m for m in got if isinstance(m, tuple)]

"""The page in a real browser (Playwright driving Debian's chromium): the first image,
its pixels against fray.render, a saved colour arriving, a syntax error shown over the
kept image."""

import os
import shutil

import numpy as np
import pytest
from conftest import GREEN, RED, save  # tests/preview/conftest.py

import fray
from fray.io.png import to_srgb8
from fray.preview.server import Background, Preview
from fray.preview.source import SceneSource
from fray.scene.loader import load_scene

sync_api = pytest.importorskip(
    "playwright.sync_api", reason="Playwright for Python is not installed (pip install "
    "playwright; it is in fray's dev extra)")

CHROMIUM = os.environ.get("FRAY_CHROMIUM") or shutil.which("chromium") or \
    shutil.which("chromium-browser")
if CHROMIUM is None:
    pytest.skip("no chromium on PATH (Debian: apt-get install chromium; or set "
                "FRAY_CHROMIUM to a Chromium binary)", allow_module_level=True)

W, H = 32, 24
PIXELS = f"""() => Array.from(document.getElementById("view").getContext("2d")
    .getImageData(0, 0, {W}, {H}).data)"""


def _expected(path, params=None):
    scene, _ = load_scene(str(path), params)
    return to_srgb8(fray.render(scene, W, H).beauty)


def _shown(page):
    rgba = np.array(page.evaluate(PIXELS), dtype=np.uint8).reshape(H, W, 4)
    return rgba[..., :3]


def test_page_follows_saves(scene_file):
    preview = Preview(SceneSource(str(scene_file)), W, H, 1)
    with Background(preview) as url, sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page()
            page.goto(url)
            page.wait_for_function("window.fray.final >= 1", timeout=60_000)
            assert np.array_equal(_shown(page), _expected(scene_file))
            assert page.locator("#params input").count() == 6
            assert "spp" in page.inner_text("#stats")

            save(scene_file, scene_file.read_text().replace(RED, GREEN))
            page.wait_for_function("window.fray.final >= 2", timeout=30_000)
            green = _shown(page)
            assert np.array_equal(green, _expected(scene_file))
            centre = green[H // 2, W // 2].astype(int)
            assert centre[1] > centre[0] + 50  # the ball is green now

            size = page.locator("input[name=size]")  # a control: typed, then left
            size.fill("0.5")
            size.press("Tab")
            page.wait_for_function("window.fray.final >= 3", timeout=30_000)
            assert np.array_equal(_shown(page), _expected(scene_file, {"size": 0.5}))

            frames = page.evaluate("window.fray.frames")
            green = _shown(page)
            save(scene_file, scene_file.read_text().replace("def scene(", "def scene(:"))
            page.wait_for_function("window.fray.error !== ''", timeout=30_000)
            message = page.inner_text("#error")
            assert f"{scene_file}:6: syntax error" in message and "\n" not in message
            assert page.evaluate("window.fray.frames") == frames
            assert np.array_equal(_shown(page), green)  # the last good image stays
        finally:
            browser.close()

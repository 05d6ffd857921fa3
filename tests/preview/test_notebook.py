"""fray.show in a notebook (IPython's display, recorded) and Image._repr_png_."""

import io
import sys

import numpy as np
import pytest
from PIL import Image as PILImage

import fray
from fray.io.png import to_srgb8
from fray.scene.loader import load_scene


def _decode(png):
    return np.asarray(PILImage.open(io.BytesIO(png)).convert("RGB"))


def test_repr_png_is_the_srgb_beauty():
    beauty = np.random.default_rng(1).uniform(0, 1.2, (5, 7, 3)).astype(np.float32)
    assert np.array_equal(_decode(fray.Image(beauty)._repr_png_()), to_srgb8(beauty))


def test_show_updates_one_display_handle(scene_file, monkeypatch):
    display = pytest.importorskip("IPython.display", reason="IPython is not installed")
    calls = []

    class Handle:
        def update(self, obj):
            calls.append(("update", obj))

    def fake_display(obj, display_id=False):
        calls.append(("display", obj))
        assert display_id is True
        return Handle()

    monkeypatch.setattr(display, "display", fake_display)
    img = fray.show(str(scene_file), 32, 24, spp=2)
    assert [c[0] for c in calls] == ["display", "update", "update"]
    pictures = [_decode(c[1].data) for c in calls]
    assert {p.shape for p in pictures} == {(24, 32, 3)}  # the quarter pass blown up
    scene, _ = load_scene(str(scene_file))
    want = to_srgb8(fray.render(scene, 32, 24, spp=2).beauty)
    assert np.array_equal(pictures[-1], want) and np.array_equal(to_srgb8(img.beauty), want)


def test_show_without_ipython_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "IPython", None)
    with pytest.raises(ImportError, match=r"fray.show needs IPython \(pip install ipython\)"):
        fray.show(fray.Scene(camera=fray.look_at((0, 0, 4), (0, 0, 0))))

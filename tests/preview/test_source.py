"""The preview's scene source: parameters from scene()'s signature, a fresh load after
every save, local modules reloaded too."""

import py_compile
import sys

import pytest

from fray.preview.source import Param, SceneSource, parameters
from fray.scene.loader import SceneError


def test_parameters_from_the_signature(scene_file):
    assert parameters(scene_file) == [
        Param("size", "number", "0.8"), Param("ground", "colour", "(0.5, 0.5, 0.5)"),
        Param("label", "text", "'ball'"), Param("steps", "integer", "3"),
        Param("shiny", "bool", "False"), Param("centre", "literal", "None")]


def test_parameters_of_odd_signatures(tmp_path):
    f = tmp_path / "odd.py"
    f.write_text("import math\n"
                 "def scene(a, b=math.pi, *, c=[1, 2], d=(2, 0, 0), **rest):\n    pass\n")
    assert parameters(f) == [Param("a", "literal", None), Param("b", "literal", None),
                             Param("c", "literal", "[1, 2]"), Param("d", "literal", "(2, 0, 0)")]
    f.write_text("def scene(:\n")
    assert parameters(f) == []  # the page shows the syntax error instead


def test_a_save_of_a_local_module_is_picked_up(tmp_path, monkeypatch):
    """scene.py imports helper.py from its folder: a save of helper.py (the same length,
    within the same second) must change the next load; the stale module and its .pyc
    would otherwise win."""
    monkeypatch.syspath_prepend(str(tmp_path))
    (tmp_path / "helper_for_preview.py").write_text("COLOUR = (0.8, 0.1, 0.1)\n")
    (tmp_path / "scene.py").write_text(
        "import fray\nimport helper_for_preview\n"
        "from fray.geometry.primitives import sphere\n"
        "def scene():\n"
        "    return fray.Scene(camera=fray.look_at((0, 0, 4), (0, 0, 0)), objects=[fray.obj(\n"
        "        sphere((0, 0, 0), 1.0), fray.matte(helper_for_preview.COLOUR))])\n")
    source = SceneSource(str(tmp_path / "scene.py"))
    colour = lambda s: tuple(s.objects[0].material.color)  # noqa: E731
    first, _ = source.load({})
    assert colour(first) == pytest.approx((0.8, 0.1, 0.1))
    py_compile.compile(str(tmp_path / "helper_for_preview.py"))  # as `python` leaves it
    (tmp_path / "helper_for_preview.py").write_text("COLOUR = (0.1, 0.8, 0.1)\n")
    second, _ = source.load({}, changed=[tmp_path / "helper_for_preview.py"])
    assert colour(second) == pytest.approx((0.1, 0.8, 0.1))
    assert "fray" in sys.modules and "fray.scene.loader" in sys.modules  # fray itself stays


def test_load_errors_are_scene_errors(tmp_path):
    f = tmp_path / "s.py"
    f.write_text("def scene():\n    return 1 / 0\n")
    with pytest.raises(SceneError, match=r"s\.py:2: error in scene\(\): ZeroDivisionError"):
        SceneSource(str(f)).load({})

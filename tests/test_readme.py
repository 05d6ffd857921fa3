"""The README's code must keep working: its scene example renders, its snippets run."""

import re
from pathlib import Path

import pytest

from fray.cli import main

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_scene_example_renders(tmp_path):
    scene = tmp_path / "myscene.py"
    scene.write_text(BLOCKS[0], encoding="utf-8")
    out = tmp_path / "out.exr"
    assert main(["render", str(scene), "-W", "32", "-H", "24", "--quiet", "-o", str(out)]) == 0
    assert out.exists()


@pytest.mark.parametrize("index", range(1, len(BLOCKS)))
def test_snippet_runs(index, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # snippets may save files
    exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), {})

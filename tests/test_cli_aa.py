"""`fray render --aa` and `fray warmup` on the command line."""

import os
import sys

import pytest
from test_cli import run_bad  # pytest puts tests/ on sys.path (exit 2, one message)

from fray.cli import main
from fray.engine.image import Image


def test_aa_render_records_its_samples(tmp_path, capsys):
    out = tmp_path / "s.exr"
    assert main(["render", "screw", "-W", "16", "-H", "12", "--aa", "0.3", "--aa-depth", "1",
                 "--quiet", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "aa 0.3 (" in err
    img = Image.load(out)
    n = img["samples"]
    assert int(float(img.metadata["samples"])) == int(n.sum()) > 16 * 12
    assert set(n.ravel().tolist()) <= {1.0, 5.0}


@pytest.mark.parametrize("argv, needle", [
    (["--aa", "-1"], "must be >= 0"),
    (["--aa", "x"], "expected a number"),
    (["--aa", "0.3", "--spp", "4"], "spp"),
    (["--aa", "0.3", "--aa-depth", "9"], "aa_depth"),
])
def test_bad_aa_options(capsys, tmp_path, argv, needle):
    msg = run_bad(capsys, tmp_path, ["render", "screw", "-W", "4", "-H", "3",
                                     "-o", str(tmp_path / "x.exr"), *argv])
    assert needle in msg


def test_warmup_reports_each_scene(capsys, monkeypatch, tmp_path):
    """And leaves fray's bytecode, which Python reads even where it writes none (here
    under a private prefix, so the checkout's tree stays without it)."""
    import importlib.util

    import fray.engine.renderer as renderer

    monkeypatch.setattr(sys, "pycache_prefix", str(tmp_path / "pyc"))
    assert main(["warmup", "screw"]) == 0
    err = capsys.readouterr().err
    assert "[1/1] screw ready in" in err
    assert os.path.isfile(importlib.util.cache_from_source(renderer.__file__))

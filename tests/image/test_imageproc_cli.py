"""`fray filter`, `fray synth`, `fray snake`: float EXR (and PNG) in, EXR + PNG or SVG
out; every bad input is exit 2 with one message and no file."""

import re
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image as PILImage

import fray
from fray.cli import main
from fray.image import gaussian, unsharp

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from test_cli import run_bad  # noqa: E402  (exit 2, one message, no new file)


@pytest.fixture
def render_exr(tmp_path):
    """A float EXR as fray writes it: a bright disc on dark, alpha = the disc, an id AOV."""
    y, x = np.mgrid[0:40, 0:48]
    disc = ((x - 24) ** 2 + (y - 20) ** 2 <= 12**2).astype(np.float32)
    beauty = np.stack([disc * 2.5 + 0.05, disc * 0.5, disc * 0.1 + 0.02], axis=-1)
    path = tmp_path / "in.exr"
    fray.Image(beauty, disc, {"object_id": disc - 1}).save(path, preview=False)
    return path


def test_filter_chain_matches_the_functions(tmp_path, capsys, render_exr):
    out = tmp_path / "f.exr"
    rc = main(["filter", str(render_exr), "-o", str(out), "--op", "gaussian:2",
               "--op", "unsharp:1,0.5,mode=wrap"])
    assert rc == 0, capsys.readouterr().err
    src, got = fray.Image.load(render_exr), fray.Image.load(out)
    expect = unsharp(gaussian(src.beauty, 2.0), 1.0, 0.5, mode="wrap")
    np.testing.assert_allclose(got.beauty, expect, atol=1e-6)
    assert got.beauty.max() > 1.0  # float in, float out: nothing clamped
    np.testing.assert_array_equal(got.alpha, src.alpha)  # alpha and AOVs kept
    assert "object_id" in got.aovs and got.metadata["filter"].startswith("gaussian:2")
    assert out.with_suffix(".png").exists()


def test_filter_reads_png(tmp_path, capsys):
    png = tmp_path / "in.png"
    PILImage.fromarray(np.full((8, 10), 128, np.uint8)).save(png)
    out = tmp_path / "f.exr"
    assert main(["filter", str(png), "-o", str(out), "--op", "median:3"]) == 0
    b = fray.Image.load(out).beauty
    assert b.shape == (8, 10, 3)
    np.testing.assert_allclose(b, ((128 / 255 + 0.055) / 1.055) ** 2.4, rtol=1e-6)  # linear


def test_synth_and_snake(tmp_path, capsys, render_exr):
    out = tmp_path / "s.exr"
    assert main(["synth", "skimage:gravel", "-o", str(out), "-W", "40", "-H", "24",
                 "--seed", "3", "--iterations", "2", "--quiet"]) == 0
    assert fray.Image.load(out).beauty.shape == (24, 40, 3)
    svg = tmp_path / "c.svg"
    assert main(["snake", str(render_exr), "-o", str(svg), "--init", "circle:24,20,18",
                 "--points", "40", "--quiet"]) == 0
    pts = np.array([p.split(",") for p in re.search(r'points="([^"]+)"', svg.read_text())
                    .group(1).split()], float)
    r = np.hypot(pts[:, 0] - 24, pts[:, 1] - 20)
    assert len(pts) == 40 and np.abs(r - 12.4).max() < 1.0


@pytest.mark.parametrize("argv, needle", [
    (["filter", "IN", "-o", "OUT.exr", "--op", "blur:2"], "unknown filter op 'blur'"),
    (["filter", "IN", "-o", "OUT.exr", "--op", "gaussian:-1"], "must be > 0"),
    (["filter", "IN", "-o", "OUT.exr", "--op", "median:x"], "expected a whole number"),
    (["filter", "IN", "-o", "OUT.exr", "--op", "unsharp:1,2,3"], "at most 2"),
    (["filter", "IN", "-o", "OUT.exr", "--op", "box:3,mode=clamp"], "mode must be one of"),
    (["filter", "IN", "-o", "OUT.exr"], "at least one --op"),
    (["filter", "MISSING", "-o", "OUT.exr", "--op", "box"], "cannot read"),
    (["filter", "IN", "-o", "OUT.png", "--op", "box"], "must be an .exr"),
    (["synth", "skimage:moon", "-o", "OUT.exr"], "unknown bundled texture"),
    (["synth", "MISSING", "-o", "OUT.exr"], "cannot read"),
    (["snake", "IN", "-o", "OUT.svg", "--init", "circle:1,2"], "circle:CX,CY,R"),
    (["snake", "IN", "-o", "OUT.svg", "--init", "circle:1,2,-3"], "radius must be > 0"),
    (["snake", "IN", "-o", "OUT.exr"], "must be an .svg"),
])
def test_bad_input_is_one_line(capsys, tmp_path, render_exr, argv, needle):
    names = {"IN": str(render_exr), "MISSING": str(tmp_path / "missing.png")}
    argv = [names.get(a, a.replace("OUT", str(tmp_path / "out"))) for a in argv]
    assert needle in run_bad(capsys, tmp_path, argv)


def test_help_lists_the_op_table_and_the_parser_stays_light():
    import subprocess

    from fray.cli import _FILTER_OPS
    from fray.image.chain import describe_ops

    assert _FILTER_OPS == describe_ops()
    code = "import sys, fray.cli; fray.cli._parser(); print('scipy.ndimage' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_unreadable_file(capsys, tmp_path):
    junk = tmp_path / "junk.exr"
    junk.write_bytes(b"not an image at all")
    assert "junk.exr" in run_bad(capsys, tmp_path, ["filter", str(junk), "-o",
                                                    str(tmp_path / "o.exr"), "--op", "box"])

"""`fray image`: success writes float EXR + PNG; bad input is exit 2 with one message."""

import sys
from pathlib import Path

import numpy as np

from fray.cli import main
from fray.io.exr import read_exr
from fray.scene.loader import list_scenes

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from test_cli import run_bad, write  # noqa: E402  (exit 2, one message, no new file)


def test_fray_image_writes_a_float_exr_and_a_png(tmp_path, capsys):
    mod = write(tmp_path, "grad.py", '''\
        """A gradient."""
        import fray.image as fi

        def image(c1=(0.2, 0.4, 0.8)):
            return fi.linear_gradient(c0=0.0, c1=c1)
        ''')
    out = tmp_path / "g.exr"
    rc = main(["image", str(mod), "-o", str(out), "-W", "16", "-H", "8", "--spp", "2",
               "--set", "c1=(1.0, 0.5, 0.25)"])
    assert rc == 0, capsys.readouterr().err
    assert out.exists() and out.with_suffix(".png").exists()
    channels, meta = read_exr(out)
    assert channels["R"].dtype == np.float32 and channels["R"].shape == (8, 16)
    assert channels["G"].max() <= 0.5 and channels["G"].max() > 0.45
    assert meta["spp"] == "2" and meta["image_backend"] == "tape"


def test_the_bundled_whirl_renders(tmp_path, capsys):
    out = tmp_path / "w.exr"
    assert main(["image", "whirl", "-o", str(out), "-W", "32", "-H", "16", "--spp", "1",
                 "--set", "depth=2"]) == 0, capsys.readouterr().err
    assert out.exists()


def test_a_module_without_image_is_exit_2(tmp_path, capsys):
    mod = write(tmp_path, "noimg.py", "def scene():\n    return None\n")
    msg = run_bad(capsys, tmp_path, ["image", str(mod), "-o", str(tmp_path / "o.exr")])
    assert "defines no image() function" in msg


def test_wrong_channels_and_wrong_return_are_exit_2(tmp_path, capsys):
    mod = write(tmp_path, "two.py", "def image():\n    return lambda x, y: (x, y)\n")
    msg = run_bad(capsys, tmp_path, ["image", str(mod), "-o", str(tmp_path / "o.exr"),
                                     "-W", "4", "-H", "4"])
    assert "returned 2 channels" in msg
    mod = write(tmp_path, "num.py", "def image():\n    return 3\n")
    msg = run_bad(capsys, tmp_path, ["image", str(mod), "-o", str(tmp_path / "o.exr")])
    assert "expected a function" in msg


def test_an_unreadable_raster_is_exit_2_naming_the_line(tmp_path, capsys):
    mod = write(tmp_path, "ras.py", '''\
        import fray.image as fi

        def image():
            return fi.sample("no/such/photo.png")
        ''')
    msg = run_bad(capsys, tmp_path, ["image", str(mod), "-o", str(tmp_path / "o.exr")])
    assert "ras.py:4" in msg and "cannot read raster" in msg and "photo.png" in msg


def test_image_modules_are_not_listed_as_scenes():
    assert "whirl" not in [n for n, _ in list_scenes()]
    assert "whirl" in [n for n, _ in list_scenes("image")]

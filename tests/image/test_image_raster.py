"""sample(): rasters as images, against the raster itself and a hand-written bilinear."""

import numpy as np
import pytest
from PIL import Image as PILImage

import fray.image as fi
from fray.expr.trace import X, Y
from fray.io.exr import write_exr
from fray.io.png import srgb_encode

RNG = np.random.default_rng(3)
H, W = 5, 7
RASTER = RNG.uniform(0, 1, (H, W, 3))


def centres(w, h):
    """Plane coordinates of the pixel centres of the default window, row 0 at the top."""
    x0, y0, x1, y1 = fi.default_window(w, h)
    xs = x0 + (np.arange(w) + 0.5) * (x1 - x0) / w
    ys = y1 - (np.arange(h) + 0.5) * (y1 - y0) / h
    return np.meshgrid(xs, ys)


def as_array(v):
    return np.stack(list(v), axis=-1) if isinstance(v, fi.core.Vec) else np.asarray(v)


def test_sample_reproduces_the_raster_at_pixel_centres():
    x, y = centres(W, H)
    # up to the rounding of mapping plane coordinates to pixel coordinates
    assert np.allclose(as_array(fi.sample(RASTER)(x, y)), RASTER, rtol=0, atol=1e-12)
    grey = RASTER[..., 0]
    assert np.allclose(fi.sample(grey)(x, y), grey, rtol=0, atol=1e-12)


def test_rendering_a_sampled_raster_at_its_size_gives_it_back():
    img = fi.render_image(fi.sample(RASTER), W, H, spp=1)
    assert np.allclose(img.beauty, RASTER, rtol=0, atol=1e-7)


def test_sample_interpolates_bilinearly_between_centres():
    x, y = centres(W, H)
    dx = x[0, 1] - x[0, 0]
    dy = y[0, 0] - y[1, 0]
    s = fi.sample(RASTER)
    for tx, ty in [(0.5, 0.0), (0.0, 0.5), (0.25, 0.75), (0.9, 0.1)]:
        i, j = 2, 3  # between pixels (2..3, 3..4)
        got = as_array(s(x[i, j] + tx * dx, y[i, j] - ty * dy))
        r = RASTER
        want = ((1 - tx) * (1 - ty) * r[i, j] + tx * (1 - ty) * r[i, j + 1]
                + (1 - tx) * ty * r[i + 1, j] + tx * ty * r[i + 1, j + 1])
        assert np.allclose(got, want, atol=1e-12)


def test_border_modes():
    x, y = centres(W, H)
    a = fi.default_window(W, H)[2]
    period = 2 * a  # the window's width
    clamp = fi.sample(RASTER)
    assert np.allclose(as_array(clamp(x[2, 0] - 5.0, y[2, 0])), RASTER[2, 0])
    wrap = fi.sample(RASTER, border="wrap")
    assert np.allclose(as_array(wrap(x + period, y)), RASTER)
    mirror = fi.sample(RASTER, border="mirror")
    assert np.allclose(as_array(mirror(-x - period, y)), RASTER)  # reflected about x = -a
    const = fi.sample(RASTER, border="constant", border_value=(0.1, 0.2, 0.3))
    assert np.allclose(as_array(const(x[0, 0] - 3.0, 0.0)), [0.1, 0.2, 0.3])
    with pytest.raises(fi.ImageError, match="border"):
        fi.sample(RASTER, border="bogus")


def test_sample_covers_a_given_window():
    s = fi.sample(RASTER, window=(0, 0, W, H))  # one unit per pixel
    assert np.allclose(as_array(s(3.5, H - 2.5)), RASTER[2, 3])


def test_png_and_exr_files(tmp_path):
    bytes8 = (RASTER * 255).round().astype(np.uint8)
    PILImage.fromarray(bytes8).save(tmp_path / "r.png")
    x, y = centres(W, H)
    raw = as_array(fi.sample(fi.load_raster(tmp_path / "r.png", srgb=False))(x, y))
    assert np.allclose(raw, bytes8 / 255.0)
    linear = as_array(fi.sample(tmp_path / "r.png")(x, y))
    assert np.allclose(srgb_encode(linear), bytes8 / 255.0, atol=1e-6)
    PILImage.fromarray(bytes8[..., 0]).save(tmp_path / "g.png")
    assert fi.load_raster(tmp_path / "g.png").shape == (H, W, 1)
    chans = {c: RASTER[..., i].astype(np.float32) for i, c in enumerate("RGB")}
    write_exr(tmp_path / "r.exr", chans)
    got = as_array(fi.sample(tmp_path / "r.exr")(x, y))
    assert np.allclose(got, RASTER.astype(np.float32), rtol=0, atol=1e-12)


def test_an_unreadable_raster_is_one_clear_error(tmp_path):
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not a png")
    for p in (bad, tmp_path / "missing.exr", tmp_path / "missing.png"):
        with pytest.raises(fi.ImageError, match="cannot read raster"):
            fi.sample(p)
    with pytest.raises(fi.ImageError, match="shape"):
        fi.sample(np.zeros((4, 4, 2)))


def test_rasters_fall_back_to_numpy_and_refuse_the_tape():
    s = fi.sample(RASTER)
    with pytest.raises(fi.ImageError, match="tape"):
        s(X, Y)
    img = fi.render_image(fi.rotate(s, 10), 8, 6, spp=4)
    assert img.metadata["image_backend"] == "numpy"
    with pytest.raises(fi.ImageError, match="tape"):
        fi.render_image(s, 8, 6, backend="tape")

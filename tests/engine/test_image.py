"""Image: the render result, its EXR channel layout, PNG preview and EXR round trip."""

import time

import numpy as np
import pytest
from PIL import Image as PILImage

import fray
from fray.engine import image as image_module
from fray.engine.image import DEPTH_MISS, Image
from fray.io.atomic import OutputError
from fray.io.exr import ExrError, read_exr, write_exr
from fray.io.png import to_srgb8

H, W = 6, 10


def _image(rng=None, **metadata):
    rng = rng or np.random.default_rng(0)
    hit = rng.random((H, W)) < 0.7
    depth = np.where(hit, rng.random((H, W)) * 50, np.inf).astype(np.float32)
    normal = rng.standard_normal((H, W, 3)).astype(np.float32)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    normal[~hit] = 0
    ids = np.where(hit, rng.integers(0, 100_000, (H, W)), -1).astype(np.float32)
    aovs = {
        "depth": depth,
        "normal": normal,
        "albedo": rng.random((H, W, 3)).astype(np.float32) * hit[..., None],
        "object_id": ids,
    }
    meta = {"spp": 16, "seed": 7, "render_time": 1.25, "scene": "spheres.py", **metadata}
    return Image(rng.random((H, W, 3)) * 4, hit.astype(np.float32), aovs, meta)


def test_attributes_and_metadata():
    img = _image(exposure_note="x")
    assert (img.width, img.height) == (W, H)
    assert img.beauty.dtype == np.float32 and img.beauty.shape == (H, W, 3)
    assert img.alpha.dtype == np.float32 and img.alpha.shape == (H, W)
    assert img["beauty"] is img.beauty and img["alpha"] is img.alpha
    assert img["depth"] is img.aovs["depth"]
    assert img.names == ["beauty", "alpha", "depth", "normal", "albedo", "object_id"]
    assert "normal" in img and "nope" not in img
    assert img.metadata["renderer"] == f"fray {fray.__version__}"
    assert img.metadata["width"] == W and img.metadata["height"] == H
    assert img.metadata["spp"] == 16 and img.metadata["exposure_note"] == "x"
    with pytest.raises(KeyError, match="no AOV 'nope'"):
        img["nope"]


def test_defaults_and_size_wins_over_metadata():
    img = Image(np.zeros((2, 3, 3)), metadata={"width": 99})
    assert np.array_equal(img.alpha, np.ones((2, 3), np.float32))
    assert img.aovs == {}
    assert img.metadata["width"] == 3


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"beauty": np.zeros((2, 3))}, "beauty"),
        ({"alpha": np.zeros((3, 2))}, "alpha"),
        ({"aovs": {"depth": np.zeros((2, 3, 1))}}, "depth"),
        ({"aovs": {"normal": np.zeros((2, 3))}}, "normal"),
        ({"aovs": {"extra": np.zeros((2, 3, 2))}}, "extra"),
        ({"aovs": {"bad name": np.zeros((2, 3))}}, "identifier"),
        ({"aovs": {"alpha": np.zeros((2, 3))}}, "taken"),
    ],
)
def test_rejects_bad_shapes_and_names(kwargs, message):
    args = {"beauty": np.zeros((2, 3, 3)), **kwargs}
    with pytest.raises(ValueError, match=message):
        Image(**args)


def test_exr_channel_layout(tmp_path):
    img = _image()
    paths = img.save(tmp_path / "r.exr")
    assert paths == [tmp_path / "r.exr", tmp_path / "r.png"]
    channels, meta = read_exr(paths[0])
    assert set(channels) == {
        "R", "G", "B", "A", "depth.Z", "normal.X", "normal.Y", "normal.Z",
        "albedo.R", "albedo.G", "albedo.B", "object.id",
    }  # fmt: skip
    assert np.array_equal(channels["G"], img.beauty[..., 1])
    assert np.array_equal(channels["normal.Z"], img["normal"][..., 2])
    misses = np.isinf(img["depth"])
    assert misses.any()
    assert np.all(channels["depth.Z"][misses] == DEPTH_MISS)  # finite on disk
    assert np.array_equal(channels["depth.Z"][~misses], img["depth"][~misses])
    assert np.all(channels["object.id"][misses] == -1)
    assert meta["spp"] == "16" and meta["scene"] == "spheres.py"
    assert meta["renderer"] == f"fray {fray.__version__}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.exr", "r.png"]


@pytest.mark.parametrize("half", [False, True])
def test_round_trip(tmp_path, half):
    img = _image()
    img.save(tmp_path / "r.exr", half=half)
    back = Image.load(tmp_path / "r.exr")
    assert (back.width, back.height) == (W, H)
    assert back.names == img.names
    assert back.metadata == img.metadata  # numbers come back as numbers
    assert isinstance(back.metadata["render_time"], float)
    for name in img.names:
        assert back[name].dtype == np.float32, name
        if half and name not in ("depth", "object_id"):
            expected = img[name].astype(np.float16).astype(np.float32)
        else:
            expected = img[name]
        assert np.array_equal(back[name], expected), name
    assert np.isposinf(back["depth"]).sum() == np.isposinf(img["depth"]).sum()


def test_ids_exact_in_half_mode(tmp_path):
    ids = np.arange(H * W, dtype=np.float32).reshape(H, W) * 99_991 - 1  # up to ~6e6
    ids[0, 0] = -1
    img = Image(np.zeros((H, W, 3)), aovs={"object_id": ids})
    img.save(tmp_path / "i.exr", half=True, preview=False)
    assert np.array_equal(Image.load(tmp_path / "i.exr")["object_id"], ids)


def test_extra_aovs_round_trip(tmp_path):
    rng = np.random.default_rng(5)
    aovs = {"position": rng.random((H, W, 3)), "cost": rng.random((H, W))}
    img = Image(rng.random((H, W, 3)), aovs=aovs)
    img.save(tmp_path / "e.exr", preview=False)
    channels, _ = read_exr(tmp_path / "e.exr")
    assert {"position.X", "position.Y", "position.Z", "cost"} <= set(channels)
    back = Image.load(tmp_path / "e.exr")
    assert sorted(back.aovs) == ["cost", "position"]
    for name, data in aovs.items():
        assert np.array_equal(back[name], data.astype(np.float32))


def test_preview_png(tmp_path):
    img = _image()
    img.save(tmp_path / "r.exr", exposure=-1.0)
    with PILImage.open(tmp_path / "r.png") as im:
        assert im.size == (W, H) and im.mode == "RGB"
        assert np.array_equal(np.asarray(im), to_srgb8(img.beauty, -1.0))
        assert im.text["spp"] == "16"


def test_no_preview(tmp_path):
    assert _image().save(tmp_path / "r.exr", preview=False) == [tmp_path / "r.exr"]
    assert [p.name for p in tmp_path.iterdir()] == ["r.exr"]


def test_save_requires_exr_suffix(tmp_path):
    with pytest.raises(OutputError, match=r"\.exr"):
        _image().save(tmp_path / "r.png")
    assert list(tmp_path.iterdir()) == []


def test_failed_preview_leaves_neither_file(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(image_module, "write_png", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        _image().save(tmp_path / "r.exr")
    assert list(tmp_path.iterdir()) == []


def test_failed_exr_waits_for_the_preview_and_leaves_neither_file(tmp_path, monkeypatch):
    """The PNG is written on a second thread meanwhile: joined before the temporary
    files go, and the EXR's error is the one raised."""
    written, real_png = [], image_module.write_png

    def slow_png(*args, **kwargs):
        time.sleep(0.2)  # still writing when the EXR fails
        written.append(real_png(*args, **kwargs))

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(image_module, "write_png", slow_png)
    monkeypatch.setattr(image_module, "write_exr", broken)
    with pytest.raises(OSError, match="disk full"):
        _image().save(tmp_path / "r.exr")
    assert len(written) == 1 and list(tmp_path.iterdir()) == []


def test_failed_save_keeps_previous_files(tmp_path, monkeypatch):
    _image().save(tmp_path / "r.exr")
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    monkeypatch.setattr(image_module, "write_png", lambda *a, **k: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        _image(np.random.default_rng(9)).save(tmp_path / "r.exr")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_save_missing_folder(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        _image().save(tmp_path / "no" / "r.exr")


def test_load_foreign_exr(tmp_path):
    y = np.full((2, 3), 0.5, np.float32)
    write_exr(tmp_path / "f.exr", {"R": y, "G": y, "B": y, "spp": y}, {"spp": "many"})
    back = Image.load(tmp_path / "f.exr")
    assert np.array_equal(back.alpha, np.ones((2, 3), np.float32))
    assert back.metadata["spp"] == "many"  # unparseable text stays text
    assert np.array_equal(back["spp"], y)


def test_load_needs_rgb(tmp_path):
    write_exr(tmp_path / "z.exr", {"depth.Z": np.zeros((2, 2))})
    with pytest.raises(ExrError, match="no channel R, G, B"):
        Image.load(tmp_path / "z.exr")
    with pytest.raises(FileNotFoundError):
        Image.load(tmp_path / "missing.exr")

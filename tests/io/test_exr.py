"""EXR round trips, checked against OpenEXR's own reader and, if installed, exrheader."""

import os
import shutil
import subprocess

import numpy as np
import OpenEXR
import pytest

from fray.io.atomic import OutputError
from fray.io.exr import ExrError, read_exr, write_exr
from fray.io.info import describe_exr

H, W = 9, 13


def _channels(rng):
    ids = rng.integers(-1, 5_000_000, size=(H, W)).astype(np.float32)  # > 2048: not exact in half
    return {
        "R": rng.random((H, W), np.float32),
        "G": rng.random((H, W), np.float32),
        "B": rng.random((H, W), np.float32),
        "A": np.ones((H, W), np.float32),
        "depth.Z": rng.random((H, W), np.float32) * 100,
        "normal.X": rng.standard_normal((H, W)).astype(np.float32),
        "normal.Y": rng.standard_normal((H, W)).astype(np.float32),
        "normal.Z": rng.standard_normal((H, W)).astype(np.float32),
        "albedo.R": rng.random((H, W), np.float32),
        "albedo.G": rng.random((H, W), np.float32),
        "albedo.B": rng.random((H, W), np.float32),
        "object.id": ids,
    }


METADATA = {
    "renderer": "fray 0.1.0",
    "spp": 16,
    "seed": 12345678901234567890,
    "render_time": 0.1,  # not exact in float32
    "exposure": np.float32(0.1),
    "scene": "scenes/ünïcode screw.py",
}


def test_float_round_trip(tmp_path):
    channels = _channels(np.random.default_rng(1))
    path = write_exr(tmp_path / "a.exr", channels, METADATA)
    assert path == tmp_path / "a.exr"
    back, meta = read_exr(path)
    assert set(back) == set(channels)
    for name, data in channels.items():
        assert back[name].dtype == np.float32, name
        assert np.array_equal(back[name], data), name
    assert meta == {
        "renderer": "fray 0.1.0",
        "spp": "16",
        "seed": "12345678901234567890",
        "render_time": "0.1",
        "exposure": str(float(np.float32(0.1))),  # the exact float32 value
        "scene": "scenes/ünïcode screw.py",
    }
    assert float(meta["render_time"]) == 0.1
    assert np.float32(float(meta["exposure"])) == np.float32(0.1)
    assert [p.name for p in tmp_path.iterdir()] == ["a.exr"]


def test_half_round_trip_keeps_ids_exact(tmp_path):
    channels = _channels(np.random.default_rng(2))
    write_exr(tmp_path / "h.exr", channels, METADATA, half=True)
    back, meta = read_exr(tmp_path / "h.exr")
    for name, data in channels.items():
        if name == "object.id":
            assert back[name].dtype == np.float32
            assert np.array_equal(back[name], data)
        else:
            assert back[name].dtype == np.float16, name
            assert np.array_equal(back[name], data.astype(np.float16)), name
    assert meta["spp"] == "16"


def test_half_full_float_override(tmp_path):
    z = np.full((2, 3), 1e6, np.float32)
    write_exr(tmp_path / "z.exr", {"Z": z, "Y": z}, half=True, full_float=("Z",))
    back, _ = read_exr(tmp_path / "z.exr")
    assert np.array_equal(back["Z"], z)
    assert np.all(np.isposinf(back["Y"]))  # 1e6 overflows half


def test_inputs_converted_to_float32(tmp_path):
    write_exr(
        tmp_path / "a.exr",
        {"Y": np.arange(6, dtype=np.float64).reshape(2, 3), "I": np.arange(6).reshape(2, 3)},
    )
    back, meta = read_exr(tmp_path / "a.exr")
    assert back["Y"].dtype == np.float32 and back["I"].dtype == np.float32
    assert back["I"].tolist() == [[0, 1, 2], [3, 4, 5]]
    assert meta == {}


def test_non_finite_values_survive(tmp_path):
    y = np.array([[np.inf, -np.inf, np.nan]], np.float32)
    write_exr(tmp_path / "a.exr", {"Y": y})
    back, _ = read_exr(tmp_path / "a.exr")
    assert np.array_equal(back["Y"], y, equal_nan=True)


@pytest.mark.parametrize(
    ("channels", "message"),
    [
        ({}, "no channels"),
        ({"Y": np.zeros(3)}, "expected"),
        ({"Y": np.zeros((2, 2)), "Z": np.zeros((2, 3))}, "the others"),
        ({"Y": np.zeros((0, 2))}, "empty"),
        ({"Y": np.zeros((2, 2), complex)}, "dtype"),
    ],
)
def test_bad_channels(tmp_path, channels, message):
    with pytest.raises(ExrError, match=message):
        write_exr(tmp_path / "a.exr", channels)
    assert list(tmp_path.iterdir()) == []


def test_reserved_metadata_key(tmp_path):
    with pytest.raises(ExrError, match="reserved"):
        write_exr(tmp_path / "a.exr", {"Y": np.zeros((2, 2))}, {"compression": "none"})
    assert list(tmp_path.iterdir()) == []


def test_missing_folder(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        write_exr(tmp_path / "no" / "a.exr", {"Y": np.zeros((2, 2))})


def test_read_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such EXR file"):
        read_exr(tmp_path / "missing.exr")
    with pytest.raises(ExrError, match="not a file"):
        read_exr(tmp_path)
    (tmp_path / "text.exr").write_text("not an image")
    with pytest.raises(ExrError, match="not an OpenEXR file"):
        read_exr(tmp_path / "text.exr")
    write_exr(tmp_path / "good.exr", {"Y": np.zeros((64, 64))})
    data = (tmp_path / "good.exr").read_bytes()
    (tmp_path / "cut.exr").write_bytes(data[: len(data) // 2])
    with pytest.raises(ExrError, match="corrupt or truncated"):
        read_exr(tmp_path / "cut.exr")


def test_describe_exr(tmp_path):
    channels = _channels(np.random.default_rng(3))
    channels["depth.Z"][0, 0] = np.finfo(np.float32).max
    channels["R"][0, 0] = np.nan
    full = ("object.id", "depth.Z")
    write_exr(tmp_path / "a.exr", channels, METADATA, half=True, full_float=full)
    text = describe_exr(tmp_path / "a.exr")
    assert f"size: {W} x {H}" in text
    assert "scanline, ZIP compression" in text
    assert "channels (12)" in text
    lines = {line.split()[0]: line for line in text.splitlines()[4:] if line.startswith("    ")}
    assert "half" in lines["R"] and "1 NaN" in lines["R"]
    assert "float (32-bit)" in lines["object.id"]
    assert "1 float32 max" in lines["depth.Z"]
    assert "metadata (6)" in text
    assert "ünïcode screw.py" in lines["scene"]
    assert lines["render_time"].split()[-1] == "0.1"
    with pytest.raises(FileNotFoundError):
        describe_exr(tmp_path / "missing.exr")


@pytest.mark.skipif(shutil.which("exrheader") is None, reason="exrheader (Debian openexr) absent")
def test_exrheader_reads_file(tmp_path):
    write_exr(tmp_path / "a.exr", _channels(np.random.default_rng(4)), METADATA, half=True)
    out = subprocess.run(
        ["exrheader", str(tmp_path / "a.exr")], capture_output=True, text=True, check=True
    ).stdout
    assert "compression (type compression): zip" in out
    assert "object.id, 32-bit floating-point" in out
    assert "R, 16-bit floating-point" in out
    assert 'spp (type string): "16"' in out
    assert 'render_time (type string): "0.1"' in out
    assert f"dataWindow (type box2i): (0 0) - ({W - 1} {H - 1})" in out


def test_threaded_compression_writes_the_same_bytes(tmp_path, monkeypatch):
    """write_exr sizes OpenEXR's pool to the cores, unless the process chose a size."""
    rng = np.random.default_rng(5)
    channels = {c: rng.random((100, 37), dtype=np.float32) for c in "RGB"}
    before = OpenEXR.global_thread_count()
    try:
        files = []
        for count in (1, 3):  # a size the process chose is kept
            OpenEXR.set_global_thread_count(count)
            files.append(write_exr(tmp_path / f"t{count}.exr", channels).read_bytes())
            assert OpenEXR.global_thread_count() == count
        OpenEXR.set_global_thread_count(0)  # OpenEXR's default: no pool
        monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3}, raising=False)
        files.append(write_exr(tmp_path / "t.exr", channels).read_bytes())
        assert OpenEXR.global_thread_count() == 4
        assert files[0] == files[1] == files[2]
    finally:
        OpenEXR.set_global_thread_count(before)

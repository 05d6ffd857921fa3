"""Tiles and frames without a cluster: `render(region=)` against the whole render,
the mosaic, and `fray animate` in this process (frames, skipping, the video, errors)."""

import numpy as np
import pytest
from dask_helpers import FPS, MOVING, H, W, reference, roundtrip, same_pixels

import fray
from fray.cli import main
from fray.distributed.assembly import Mosaic, tile_grid
from fray.scene.loader import load_scene


@pytest.mark.parametrize("kw", [{"spp": 2}, {"aa": 0.1, "aa_depth": 2}])
def test_uneven_tiles_have_the_whole_renders_pixels(warm, kw):
    scene, _ = load_scene(str(MOVING))
    whole = fray.render(scene, W, H, seed=3, **kw)
    mosaic = Mosaic(W, H)
    tiles = [(0, 0, 7, 5), (7, 0, W, 5), (0, 5, 20, H), (20, 5, W, H)]
    for region in tiles:
        tile = fray.render(scene, W, H, seed=3, region=region, **kw)
        assert tile.beauty.shape == (region[3] - region[1], region[2] - region[0], 3)
        mosaic.add(tile)
    img = mosaic.image(len(tiles))
    assert same_pixels(img, whole)
    if "aa" in kw:
        assert img.metadata["samples"] == whole.metadata["samples"]


@pytest.mark.parametrize("region", [(0, 0, 0, 4), (0, 0, W + 1, H), (-1, 0, 4, 4),
                                    (0, 0, 4.0, 4), (0, 0, 4)])
def test_a_region_outside_the_image_is_refused(region):
    scene, _ = load_scene(str(MOVING))
    with pytest.raises(ValueError, match="region must be"):
        fray.render(scene, W, H, region=region)


def test_the_tile_grid_covers_the_image_once():
    count = np.zeros((13, 21), dtype=int)
    grid = tile_grid(21, 13, 8, 5)
    for _, (x0, y0, x1, y1) in grid:
        count[y0:y1, x0:x1] += 1
    assert (count == 1).all() and [k for k, _ in grid][:4] == [(0, 0), (0, 1), (0, 2), (1, 0)]


def test_animate_here_renders_skips_and_encodes(warm, tmp_path, capsys):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    video = tmp_path / "clip.mp4"
    args = ["animate", str(MOVING), "--frames", "1:4", "-W", str(W), "-H", str(H),
            "-o", str(tmp_path / "out" / "frame_####.exr"), "--quiet"]
    assert main(args) == 0
    for n in (1, 2, 3):
        assert same_pixels(fray.Image.load(tmp_path / "out" / f"frame_{n:04d}.exr"),
                           roundtrip(reference(n), tmp_path / "ref.exr"))
    capsys.readouterr()
    assert main([*args, "--video", str(video)]) == 0
    assert "3 of 3 frames already on disk" in capsys.readouterr().err
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = reader.__next__()
    assert meta["size"] == (W, H) and meta["fps"] == pytest.approx(FPS)
    assert sum(1 for _ in reader) == 3


@pytest.mark.parametrize("extra, message", [
    (["-o", "out/frame.exr"], "needs one run of #"),
    (["-o", "out/frame_##.png"], "must be .exr"),
    (["--set", "t=2"], "t and frame come from --frames"),
    (["--video", "clip.gif"], "--video must be"),
    (["--dask", "tcp://127.0.0.1:1", "--workers", "2"], "--dask and --workers: give one"),
    (["--dask", "tls://127.0.0.1:1", "--tls-ca", "none.pem"], "no such readable file"),
    (["--workers", "2", "--require-encryption"], "the TLS options are for --dask"),
])
def test_animate_refuses_before_any_work(tmp_path, monkeypatch, capsys, extra, message):
    monkeypatch.chdir(tmp_path)
    assert main(["animate", str(MOVING), "-W", "8", "-H", "8", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not list(tmp_path.rglob("*.exr"))


def test_a_scene_without_time_is_not_animated(capsys):
    assert main(["animate", "showcase", "-W", "8", "-H", "8"]) == 2
    assert "takes neither t nor frame" in capsys.readouterr().err


def test_screw_twists_with_t_and_is_the_still_at_t0(warm):
    def img(**when):
        return fray.render(load_scene("screw", **when)[0], 16, 12)

    still = img()
    assert same_pixels(img(t=0.0, frame=0), still)
    assert not np.array_equal(img(t=1.25, frame=30).beauty, still.beauty)


@pytest.mark.parametrize("sampler", ["independent", "sobol"])
def test_animate_passes_the_sampler_to_its_frames(warm, tmp_path, sampler):
    out = tmp_path / "frame_####.exr"
    assert main(["animate", str(MOVING), "--frames", "0:1", "-W", str(W), "-H", str(H),
                 "--integrator", "path", "--sampler", sampler, "-o", str(out), "--quiet"]) == 0
    assert fray.Image.load(tmp_path / "frame_0000.exr").metadata["sampler"] == sampler

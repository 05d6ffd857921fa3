"""The `fray` command: the bad-input cases of issue 2 (exit 2, one message, no file), the
success path, `fray scenes`, `fray info`, --half, and Ctrl-C's partial image."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import fray
from fray.cli import main
from fray.io.exr import read_exr

GOOD_SCENE = '''\
"""A small test scene: one sphere on a plane."""
import fray
from fray.geometry.primitives import plane, sphere


def scene(radius=0.5, color=(0.8, 0.2, 0.2)):
    return fray.Scene(
        camera=fray.look_at((0, 1, 4), (0, 0.4, 0), fov=40),
        objects=[fray.obj(plane(size=10.0), fray.matte(), name="ground"),
                 fray.obj(sphere((0, radius, 0), radius), fray.matte(color), name="ball")],
        lights=[fray.point_light((2, 4, 3), intensity=20.0)],
    )
'''


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text), encoding="utf-8")
    return p


def line_of(path, needle):
    """1-based number of the line of `path` containing `needle`."""
    for i, line in enumerate(path.read_text().splitlines(), 1):
        if needle in line:
            return i
    raise AssertionError(f"{needle!r} not in {path}")


def run_bad(capsys, tmp_path, argv):
    """Run the CLI; check exit 2, one error message and no new file; return the message."""
    before = set(tmp_path.rglob("*"))
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("fray: error: ")
    assert set(tmp_path.rglob("*")) == before
    return lines[0]


def render_args(scene, out, *extra):
    return ["render", str(scene), "-o", str(out), "-W", "32", "-H", "24", "--quiet", *extra]


# -- bad input -------------------------------------------------------------------------------------


def test_scene_path_that_does_not_exist(capsys, tmp_path):
    missing = tmp_path / "nope.py"
    msg = run_bad(capsys, tmp_path, render_args(missing, tmp_path / "out.exr"))
    assert str(missing) in msg and "not found" in msg


def test_unknown_bundled_scene_name(capsys, tmp_path):
    msg = run_bad(capsys, tmp_path, render_args("no_such_scene", tmp_path / "out.exr"))
    assert "no_such_scene" in msg and "showcase" in msg


def test_syntax_error_names_file_and_line(capsys, tmp_path):
    scene = write(tmp_path, "broken.py", """\
        import fray


        def scene():
            return fray.Scene(camera=fray.look_at((0, 0, 5))
        x = = 1
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert "syntax" in msg.lower()
    assert f"{scene}:" in msg
    lineno = int(msg.split(f"{scene}:")[1].split(":")[0])
    assert lineno in (5, 6)  # the unclosed call or the line after it


def test_exception_inside_scene_names_the_raising_line(capsys, tmp_path):
    scene = write(tmp_path, "raises.py", """\
        import fray


        def helper(k):
            return 1 / k  # boom


        def scene():
            helper(0)
            return None
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert f"{scene}:{line_of(scene, '# boom')}" in msg
    assert "ZeroDivisionError" in msg


def test_exception_at_import_time_names_the_line(capsys, tmp_path):
    scene = write(tmp_path, "import_raises.py", """\
        import fray

        VALUE = {}["missing"]


        def scene():
            return None
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert f"{scene}:3" in msg and "KeyError" in msg


def test_scene_returning_something_else(capsys, tmp_path):
    scene = write(tmp_path, "not_a_scene.py", """\
        def scene():
            return [1, 2, 3]
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert str(scene) in msg and "list" in msg and "Scene" in msg


def test_module_without_scene_function(capsys, tmp_path):
    scene = write(tmp_path, "empty.py", "X = 1\n")
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert str(scene) in msg and "scene()" in msg


def test_unknown_set_key(capsys, tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    msg = run_bad(capsys, tmp_path,
                  render_args(scene, tmp_path / "out.exr", "--set", "radius=0.3",
                              "--set", "colour=1"))
    assert "'colour'" in msg and "radius" in msg


def test_malformed_set(capsys, tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr", "--set", "radius"))
    assert "--set" in msg and "radius" in msg


@pytest.mark.parametrize("flag", [["-W", "0"], ["-H", "-3"], ["--spp", "0"]])
def test_non_positive_size(capsys, tmp_path, flag):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    msg = run_bad(capsys, tmp_path, ["render", str(scene), "-o", str(tmp_path / "out.exr"),
                                     *flag])
    assert "must be positive" in msg and flag[1] in msg and "--help" in msg


def test_nan_vertex(capsys, tmp_path):
    scene = write(tmp_path, "nan_vertex.py", """\
        import fray


        def scene():
            verts = [[0, 0, 0], [1, 0, 0], [0, float("nan"), 0]]
            tri = fray.Mesh(verts, [[0, 1, 2]], name="bad tri")  # here
            return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[fray.obj(tri)])
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert f"{scene}:{line_of(scene, '# here')}" in msg
    assert "vertex 2" in msg and "not finite" in msg


def test_face_index_out_of_range(capsys, tmp_path):
    scene = write(tmp_path, "bad_face.py", """\
        import fray


        def scene():
            verts = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
            tri = fray.Mesh(verts, [[0, 1, 2], [0, 2, 3]], name="bad tri")  # here
            return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[fray.obj(tri)])
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert f"{scene}:{line_of(scene, '# here')}" in msg
    assert "face 1" in msg and "out of range" in msg


def test_output_folder_that_cannot_be_written(capsys, tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    (tmp_path / "afile").write_text("not a folder")
    out = tmp_path / "afile" / "x.exr"
    msg = run_bad(capsys, tmp_path, render_args(scene, out))
    assert str(out) in msg


def test_output_folder_that_does_not_exist(capsys, tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    out = tmp_path / "missing" / "x.exr"
    msg = run_bad(capsys, tmp_path, render_args(scene, out))
    assert str(out) in msg and "does not exist" in msg


def test_output_that_is_not_exr(capsys, tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.png"))
    assert ".exr" in msg


# -- success --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """One successful render with --set, shared by the tests that read its output."""
    tmp = tmp_path_factory.mktemp("cli")
    scene = write(tmp, "good.py", GOOD_SCENE)
    out = tmp / "out.exr"
    rc = main(render_args(scene, out, "--set", "radius=0.4", "--set", "color=(0.1, 0.9, 0.1)",
                          "--spp", "2", "--seed", "7"))
    return rc, tmp, scene, out


def test_render_writes_exr_and_png(rendered):
    rc, tmp, scene, out = rendered
    assert rc == 0
    assert out.is_file() and out.with_suffix(".png").is_file()
    # nothing else, no temporaries left behind
    assert sorted(p.name for p in tmp.iterdir()) == ["good.py", "out.exr", "out.png"]
    img = fray.Image.load(out)
    assert img.beauty.shape == (24, 32, 3)
    assert img.metadata["spp"] in (2, "2") and img.metadata["seed"] in (7, "7")
    assert str(scene) in str(img.metadata["scene"])
    # --set reached scene(): the ball is green
    centre = img.beauty[12, 16]
    assert img["object_id"][12, 16] == 1 and centre[1] > 3 * centre[0]


def test_render_success_message(capsys, tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    out = tmp_path / "o.exr"
    assert main(render_args(scene, out)) == 0
    err = capsys.readouterr().err
    assert str(out) in err and "32x24" in err and "error" not in err


def test_scenes_lists_showcase_with_its_docstring(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.split()[0] == "showcase")
    assert "mirror sphere" in line and "glass sphere" in line


def test_info_prints_channels_and_metadata(capsys, rendered):
    _, _, _, out = rendered
    assert main(["info", str(out)]) == 0
    text = capsys.readouterr().out
    for ch in ("R", "G", "B", "A", "depth.Z", "normal.X", "normal.Y", "normal.Z",
               "albedo.R", "albedo.G", "albedo.B", "object.id"):
        assert any(ln.split()[0] == ch for ln in text.splitlines() if ln.strip()), ch
    meta = {ln.split()[0]: ln.split()[1] for ln in text.splitlines()
            if len(ln.split()) == 2}
    assert meta.get("spp") == "2" and meta.get("seed") == "7"
    assert "32 x 24" in text


def test_info_on_a_bad_file(capsys, tmp_path):
    bad = tmp_path / "bad.exr"
    bad.write_bytes(b"not an exr")
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err


def test_half_writes_half_channels(tmp_path):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    out = tmp_path / "half.exr"
    assert main(render_args(scene, out, "--half")) == 0
    channels, _ = read_exr(out)
    assert channels["R"].dtype == np.float16 and channels["normal.X"].dtype == np.float16
    assert channels["object.id"].dtype == np.float32
    full = tmp_path / "full.exr"
    assert main(render_args(scene, full)) == 0
    assert read_exr(full)[0]["R"].dtype == np.float32


# -- Ctrl-C ----------------------------------------------------------------------------------------


def _small_scene():
    from fray.geometry.primitives import sphere

    return fray.Scene(camera=fray.look_at((0, 0, 5)),
                      objects=[fray.obj(sphere((0, 0, 0), 1.0))],
                      lights=[fray.point_light((2, 3, 4), intensity=10.0)])


def test_keyboard_interrupt_keeps_the_finished_bands():
    calls = []

    def progress(done, total):
        calls.append((done, total))
        raise KeyboardInterrupt

    with pytest.raises(fray.RenderInterrupted) as exc:
        fray.render(_small_scene(), 32, 24, progress=progress, bands=4)
    img = exc.value.image
    assert calls == [(4, 24)]
    assert img.metadata["rows_done"] == 4
    assert img.beauty.shape == (24, 32, 3)
    assert np.all(img.beauty[4:] == 0) and np.all(img["object_id"][4:] == -1)
    assert np.all(np.isfinite(img.beauty))


def test_cli_writes_partial_image_on_interrupt(capsys, tmp_path, monkeypatch):
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    real_render = fray.render

    def interrupted_render(*args, **kwargs):
        calls = []

        def progress(done, total):
            calls.append(done)
            raise KeyboardInterrupt

        kwargs.update(progress=progress, bands=4)
        return real_render(*args, **kwargs)

    monkeypatch.setattr(fray, "render", interrupted_render)
    out = tmp_path / "out.exr"
    rc = main(render_args(scene, out))
    err = capsys.readouterr().err
    partial = tmp_path / "out.partial.exr"
    assert rc == 130  # 128 + SIGINT, as a shell reports a Ctrl-C
    assert partial.is_file() and not out.exists() and not out.with_suffix(".png").exists()
    assert str(partial) in err and "interrupted" in err
    img = fray.Image.load(partial)
    assert int(img.metadata["rows_done"]) == 4 and img.beauty.shape == (24, 32, 3)


def test_read_only_output_folder(capsys, tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root can write anywhere")
    scene = write(tmp_path, "good.py", GOOD_SCENE)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        msg = run_bad(capsys, tmp_path, render_args(scene, ro / "x.exr"))
    finally:
        ro.chmod(0o700)
    assert str(ro / "x.exr") in msg and "not writable" in msg


def test_nan_light_position(capsys, tmp_path):
    scene = write(tmp_path, "nan_light.py", """\
        import fray
        from fray.geometry.primitives import sphere


        def scene():
            lamp = fray.point_light((float("nan"), 2, 3), intensity=10)  # here
            return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[fray.obj(sphere())],
                              lights=[lamp])
    """)
    msg = run_bad(capsys, tmp_path, render_args(scene, tmp_path / "out.exr"))
    assert f"{scene}:{line_of(scene, '# here')}" in msg


def test_console_entry_point_exit_code(tmp_path):
    missing = tmp_path / "missing.py"
    res = subprocess.run([sys.executable, "-m", "fray.cli", "render", str(missing),
                          "-o", str(tmp_path / "out.exr"), "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [f"fray: error: scene file not found: {missing}"]
    assert list(tmp_path.iterdir()) == []

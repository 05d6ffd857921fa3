"""Issue 11 as tests: a catalogue of bad inputs to `fray` (scene code, values, paths, signals,
corrupt files), each checked for exit status 2 (or 128 + signal), one `fray: error:` line
naming the culprit, and no file written or damaged; and a fuzzer of the public
constructors and of `fray render`'s options."""

import errno
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fray
from fray.cli import main
from fray.io.exr import write_exr

PRECIOUS = b"an earlier render, not to be touched"

PARTS = {
    "camera": "fray.look_at((0, 1, 4), (0, 0.4, 0), fov=40)",
    "material": "fray.matte()",
    "light": "fray.point_light((2, 4, 3), intensity=20.0)",
    "sky": "fray.Sky()",
    "ambient": "(0.1, 0.1, 0.1)",
}

TEMPLATE = """\
import fray
from fray.geometry.primitives import sphere


def scene(**params):
    camera = {camera}
    material = {material}
    light = {light}
    sky = {sky}
    ambient = {ambient}
    return fray.Scene(camera=camera, objects=[fray.obj(sphere((0, 0.5, 0), 0.5), material)],
                      lights=[light], background=sky, ambient=ambient)
"""


def scene_text(**parts):
    return TEMPLATE.format(**{**PARTS, **parts})


def write(folder, name, text):
    p = folder / name
    p.write_text(textwrap.dedent(text), encoding="utf-8")
    return p


def snapshot(folder):
    return {p: (p.read_bytes() if p.is_file() else None) for p in folder.rglob("*")}


def one_error_line(err):
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("fray: error: "), err
    return lines[0]


def run_bad(capsys, folder, argv, code=2):
    """Run the CLI with a precious out.exr in place; check the status, the one line, and
    that nothing was written or changed; return the line."""
    (folder / "out.exr").write_bytes(PRECIOUS)
    before = snapshot(folder)
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == code, err
    assert snapshot(folder) == before
    return one_error_line(err)


def args(scene, out, *extra):
    return ["render", str(scene), "-o", str(out), "-W", "8", "-H", "6", "--quiet", *extra]


# -- values in the scene: each is refused on the line that gives it ----------------------------

NAN = 'float("nan")'
INF = 'float("inf")'
VALUE_CASES = [
    ("material", f"fray.Material(emission=({NAN}, 0, 0))", "material emission"),
    ("material", "fray.Material(emission=(-1, 0, 0))", "material emission"),
    ("material", "fray.Material(emission=(1e300, 0, 0))", "material emission"),
    ("material", "fray.Material(shininess=-1)", "material shininess"),
    ("material", f"fray.Material(shininess={NAN})", "material shininess"),
    ("material", "fray.Material(ambient=-0.5)", "material ambient"),
    ("material", f"fray.Material(ior={NAN})", "material ior"),
    ("material", "fray.Material(ior=0)", "material ior"),
    ("material", f"fray.Material(diffuse={NAN})", "material diffuse"),
    ("material", "fray.Material(specular=2)", "material specular"),
    ("material", f"fray.Material(color=(1, {INF}, 0))", "material color"),
    ("material", 'fray.Material(reflection="lots")', "material reflection"),
    ("material", 'fray.Material(metallic="yes")', "material metallic"),
    ("material", "fray.plastic(shininess=-3)", "material shininess"),
    ("material", f"fray.glass(ior={NAN})", "material ior"),
    ("light", f"fray.point_light(({NAN}, 2, 3))", "light position"),
    ("light", "fray.point_light((1, 2, 3), intensity=-1)", "light intensity"),
    ("light", f"fray.point_light((1, 2, 3), intensity={INF})", "light intensity"),
    ("light", f"fray.point_light((1, 2, 3), color=(1, {NAN}, 1))", "light colour"),
    ("light", "fray.point_light((1, 2, 3), color=(-1, 1, 1))", "light colour"),
    ("light", "fray.directional_light((0, 0, 0))", "zero length"),
    ("light", f"fray.directional_light((0, {NAN}, -1))", "light direction"),
    ("light", "fray.sphere_light((0, 3, 0), -1)", "sphere light radius"),
    ("light", f"fray.sphere_light((0, 3, 0), {NAN})", "sphere light radius"),
    ("light", "fray.sphere_light((0, 3, 0), 1, samples=0)", "sphere light samples"),
    ("light", "fray.sphere_light((0, 3, 0), 1, samples=10**12)", "sphere light samples"),
    ("light", "fray.sphere_light((0, 3, 0), 1, samples=2.5)", "sphere light samples"),
    ("light", "fray.rect_light((0, 3, 0), (1, 0, 0), (2, 0, 0))", "non-parallel"),
    ("light", "fray.rect_light((0, 3, 0), (1, 0, 0), (0, 0, 1), samples=-4)", "samples"),
    ("camera", f"fray.look_at((0, 1, 4), up=(0, {NAN}, 0))", "camera up"),
    ("camera", f"fray.look_at(({NAN}, 1, 4))", "camera eye"),
    ("camera", f"fray.look_at((0, 1, 4), fov={NAN})", "camera fov"),
    ("camera", "fray.look_at((0, 1, 4), fov=180)", "camera fov"),
    ("camera", "fray.look_at((0, 0, 0))", "coincide"),
    ("camera", "fray.look_at((0, 4, 0), up=(0, 1, 0))", "parallel"),
    ("camera", "fray.look_at((1e30, 0, 0))", "camera eye"),
    ("camera", 'fray.look_at("here")', "camera eye"),
    ("sky", f"fray.Sky(horizon=({NAN}, 0, 0))", "sky horizon"),
    ("sky", "fray.Sky(zenith=(-1, 0, 0))", "sky zenith"),
    ("sky", f"fray.Sky.constant(({INF}, 1, 1))", "sky horizon"),
    ("ambient", f"({NAN}, 0.1, 0.1)", "scene ambient"),
    ("ambient", "(-0.1, 0.1, 0.1)", "scene ambient"),
    ("ambient", "(0.1, 0.1)", "scene ambient"),
]


@pytest.mark.parametrize(("part", "code", "names"), VALUE_CASES,
                         ids=[f"{p}:{c}" for p, c, _ in VALUE_CASES])
def test_bad_scene_value(capsys, tmp_path, part, code, names):
    scene = write(tmp_path, "bad.py", scene_text(**{part: code}))
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr"))
    # the Scene checks the ambient colour it is given; everything else is checked where made
    start = "return fray.Scene(" if part == "ambient" else f"{part} = "
    line = next(i for i, ln in enumerate(scene.read_text().splitlines(), 1)
                if ln.strip().startswith(start))
    assert f"{scene}:{line}:" in msg
    assert names in msg


# -- scene code that fails: any exception, sys.exit, at import or in scene() or in a field --------

CODE_CASES = [
    ("import nonexistent_module_xyz\n", "ModuleNotFoundError"),
    ("x = {}['key']\n", "KeyError"),
    ("raise RuntimeError('first line\\nsecond line')\n", "first line / second line"),
    ("import sys\nsys.exit(3)\n", "sys.exit(3)"),
    ("class Oops(Exception):\n    pass\n\n\nraise Oops()\n", "Oops"),
]


@pytest.mark.parametrize(("code", "names"), CODE_CASES, ids=[n for _, n in CODE_CASES])
def test_failing_import(capsys, tmp_path, code, names):
    scene = write(tmp_path, "bad.py", code + scene_text())
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr"))
    assert str(scene) in msg and names in msg


@pytest.mark.parametrize("content", [b"import fray\x00\n", b"x = '\xff\xfe'\n", None],
                         ids=["nul byte", "not utf-8", "a folder"])
def test_scene_file_that_is_not_python(capsys, tmp_path, content):
    scene = tmp_path / "odd.py"
    if content is None:
        scene.mkdir()
    else:
        scene.write_bytes(content)
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr"))
    assert str(scene) in msg


BODY_CASES = [
    ("return 1 / 0", "ZeroDivisionError"),
    ("return scene()", "RecursionError"),
    ("assert False, 'scene says no'", "scene says no"),
    ("import sys; sys.exit('bye')", "sys.exit('bye')"),
    ("import sys; sys.exit(0)", "sys.exit(0)"),
    ("raise MemoryError('too much')", "MemoryError"),
    ("return None", "returned NoneType"),
    ("return fray.Scene(camera=None)", "fray Camera"),
    ("return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[42])", "got int"),
    ("return fray.Scene(camera=fray.look_at((0, 0, 5)), lights=['lamp'])", "not a fray light"),
    ("return fray.Scene(camera=fray.look_at((0, 0, 5)), max_depth=2.5)", "max_depth"),
    ("return fray.Scene(camera=fray.look_at((0, 0, 5)), max_depth=1000)", "max_depth"),
    # malformed or too deep object trees: one line naming the file, whatever the engine says
    ("return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[fray.Object(1, None)])",
     "bad.py"),
    ("return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[fray.Group((1, 2))])",
     "bad.py"),
    # (a 1200-deep chain of groups renders now: the flattening is iterative)
    ("from fray.geometry.primitives import sphere; g = fray.group(fray.obj(sphere())); "
     "object.__setattr__(g, 'children', (g,)); "
     "return fray.Scene(camera=fray.look_at((0, 0, 5)), objects=[g])", "group contains itself"),
]


@pytest.mark.parametrize(("body", "names"), BODY_CASES, ids=[n for _, n in BODY_CASES])
def test_failing_scene_function(capsys, tmp_path, body, names):
    scene = write(tmp_path, "bad.py", f"import fray\n\n\ndef scene():\n    {body}\n")
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr"))
    assert str(scene) in msg and names in msg


def test_field_raising_during_the_render_names_its_line(capsys, tmp_path):
    scene = write(tmp_path, "field.py", """\
        import fray


        def boom(x, y, z):
            raise LookupError("no such field")  # here


        def scene():
            box = ((-1, -1, -1), (1, 1, 1))
            return fray.Scene(camera=fray.look_at((0, 0, 5)),
                              objects=[fray.obj(fray.implicit(boom, bounds=box))])
    """)
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr"))
    assert f"{scene}:5: LookupError" in msg and "no such field" in msg


# -- command-line values -------------------------------------------------------------------------

OPTION_CASES = [
    (["-W", "0"], "--width"),
    (["-W", "abc"], "--width"),
    (["-H", "-3"], "-H"),
    (["--spp", "0"], "--spp"),
    (["--spp", "1.5"], "--spp"),
    (["--seed", str(2**64)], "--seed"),
    (["--seed", "-1"], "--seed"),
    (["--seed", "x"], "--seed"),
    (["--exposure", "nan"], "--exposure"),
    (["--exposure", "inf"], "--exposure"),
    (["--exposure", "-inf"], "--exposure"),
    (["--exposure", "1e6"], "--exposure"),
    (["--threads", "0"], "--threads"),
    (["--set", "radius"], "--set"),
    (["--set", "1x=3"], "--set"),
    (["--set", "x=" + "[" * 100_000], "100000 characters"),
    (["--set", "x=" + "7" * 5000], "digits"),
    (["--bogus"], "unrecognized arguments"),
    (["-W", "100000", "-H", "100000"], "too large"),
    (["--spp", "100000000"], "GiB of memory"),
]


@pytest.mark.parametrize(("extra", "names"), OPTION_CASES,
                         ids=[" ".join(e)[:30] for e, _ in OPTION_CASES])
def test_bad_option(capsys, tmp_path, extra, names):
    scene = write(tmp_path, "good.py", scene_text())
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr", *extra))
    assert names in msg


def test_parse_error_is_one_line_with_the_help_hint(capsys, tmp_path):
    msg = run_bad(capsys, tmp_path, ["render", "--spp"])
    assert "--spp" in msg and "fray render --help" in msg


def test_too_many_light_samples_for_the_memory(capsys, tmp_path):
    light = "fray.sphere_light((0, 3, 0), 1, samples=4096)"
    scene = write(tmp_path, "soft.py", scene_text(light=light))
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / "out.exr", "--spp", "100000"))
    assert "4096 light samples" in msg and "memory" in msg


# -- output paths: all checked before the render -------------------------------------------------


def test_empty_output_name(capsys, tmp_path):
    scene = write(tmp_path, "good.py", scene_text())
    msg = run_bad(capsys, tmp_path, ["render", str(scene), "-o", "", "--quiet"])
    assert "empty" in msg


@pytest.mark.parametrize("occupied", ["out.png", "out.partial.exr", "out.exr"])
def test_a_folder_where_an_output_goes(capsys, tmp_path, occupied):
    scene = write(tmp_path, "good.py", scene_text())
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / occupied).mkdir()
    msg = run_bad(capsys, tmp_path, args(scene, sub / "out.exr"))
    assert str(sub / occupied) in msg and "directory" in msg


def test_output_name_whose_temporary_is_too_long(capsys, tmp_path):
    scene = write(tmp_path, "good.py", scene_text())
    out = tmp_path / ("x" * 240 + ".exr")
    msg = run_bad(capsys, tmp_path, args(scene, out))
    assert "longer than" in msg


@pytest.mark.parametrize("where", ["missing/out.exr", "good.py/out.exr", "out.tiff"])
def test_output_that_cannot_be(capsys, tmp_path, where):
    scene = write(tmp_path, "good.py", scene_text())
    msg = run_bad(capsys, tmp_path, args(scene, tmp_path / where))
    assert where.split("/")[0] in msg


def test_scene_file_name_that_is_not_utf8(capsys, tmp_path, monkeypatch):
    """The default output takes the scene's name, bytes and all; the metadata escapes them."""
    monkeypatch.chdir(tmp_path)
    scene = write(tmp_path, os.fsdecode(b"sc\xffne.py"), scene_text())
    assert main(["render", str(scene), "-W", "8", "-H", "6", "--quiet"]) == 0, \
        capsys.readouterr().err
    out = tmp_path / "renders" / os.fsdecode(b"sc\xffne.exr")
    assert out.is_file() and out.with_suffix(".png").is_file()
    assert "sc\\xffne.py" in fray.Image.load(out).metadata["scene"]


# -- failures after the render keep the work ----------------------------------------------------


def test_disk_full_during_the_save_keeps_the_image(capsys, tmp_path, monkeypatch):
    import fray.engine.image as image_module

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(image_module, "write_png", full)
    scene = write(tmp_path, "good.py", scene_text())
    out = tmp_path / "out.exr"
    rc = main(args(scene, out))
    msg = one_error_line(capsys.readouterr().err)
    partial = tmp_path / "out.partial.exr"
    assert rc == 2 and "No space left" in msg and f"kept in {partial}" in msg
    assert not out.exists() and not out.with_suffix(".png").exists()
    assert fray.Image.load(partial).metadata["rows_done"] == 6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "out.partial.exr"]


def test_partial_that_cannot_be_written_goes_to_the_temporary_folder(capsys, tmp_path,
                                                                     monkeypatch):
    import tempfile

    import fray.engine.image as image_module

    real = image_module.write_exr
    spare = tmp_path / "spare"
    spare.mkdir()
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(spare))

    def failing_write(path, *a, **k):
        if spare not in path.parents:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, *a, **k)

    monkeypatch.setattr(image_module, "write_exr", failing_write)
    _render_sending(monkeypatch, signal.SIGINT)
    scene = write(tmp_path, "good.py", scene_text())
    assert main(args(scene, tmp_path / "out.exr")) == 2
    msg = one_error_line(capsys.readouterr().err)
    assert f"kept in {spare / 'out.partial.exr'}" in msg
    assert fray.Image.load(spare / "out.partial.exr").metadata["rows_done"] == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "spare"]


# -- signals ---------------------------------------------------------------------------------------


def _render_sending(monkeypatch, signum, when_rows=2):
    """Make fray.render send `signum` to this process once `when_rows` rows are done."""
    real = fray.render

    def render(*a, **k):
        def progress(done, total):
            if done >= when_rows:
                os.kill(os.getpid(), signum)

        k.update(progress=progress, bands=2)
        return real(*a, **k)

    monkeypatch.setattr(fray, "render", render)


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_render_writes_the_partial(capsys, tmp_path, monkeypatch, signum, code):
    _render_sending(monkeypatch, signum)
    scene = write(tmp_path, "good.py", scene_text())
    out = tmp_path / "out.exr"
    assert main(args(scene, out)) == code
    err = capsys.readouterr().err
    assert "partial image written" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "out.partial.exr"]
    assert fray.Image.load(tmp_path / "out.partial.exr").metadata["rows_done"] == 2


def _saves_sending(monkeypatch, signum, count=1):
    """Send `signum` `count` times to this process in the middle of each EXR write."""
    import fray.engine.image as image_module

    real = image_module.write_exr

    def signalling_write(*a, **k):
        for _ in range(count):
            os.kill(os.getpid(), signum)
        return real(*a, **k)

    monkeypatch.setattr(image_module, "write_exr", signalling_write)


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_the_final_save_finishes_it(capsys, tmp_path, monkeypatch, signum, code):
    _saves_sending(monkeypatch, signum, count=2)
    scene = write(tmp_path, "good.py", scene_text())
    out = tmp_path / "out.exr"
    assert main(args(scene, out)) == code
    err = capsys.readouterr().err
    assert "while saving" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "out.exr", "out.png"]
    assert fray.Image.load(out).metadata["rows_done"] == 6


def test_sigterm_twice_during_a_real_save(tmp_path):
    """The issue's case, in a real process: SIGTERM as soon as the temporary appears, a
    second 50 ms later; the full image is kept and no temporary survives."""
    import time

    scene = write(tmp_path, "good.py", scene_text())
    out = tmp_path / "out.exr"
    proc = subprocess.Popen([sys.executable, "-m", "fray.cli", "render", str(scene), "-o",
                             str(out), "-W", "700", "-H", "700", "--quiet"],
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 100
    while proc.poll() is None and time.monotonic() < deadline:
        if any(p.name.startswith(".out.tmp-") for p in tmp_path.iterdir()):
            proc.send_signal(signal.SIGTERM)
            time.sleep(0.05)
            proc.send_signal(signal.SIGTERM)
            break
        time.sleep(0.001)
    else:
        proc.kill()
        proc.communicate()
        pytest.skip("the save was over before a signal could be sent")
    _, err = proc.communicate(timeout=100)
    assert proc.returncode == 143, err
    assert "while saving" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "out.exr", "out.png"]
    assert fray.Image.load(out).metadata["rows_done"] == 700


def test_second_ctrl_c_during_the_partial_save_loses_nothing(capsys, tmp_path, monkeypatch):
    _render_sending(monkeypatch, signal.SIGINT)
    _saves_sending(monkeypatch, signal.SIGINT, count=3)
    scene = write(tmp_path, "good.py", scene_text())
    assert main(args(scene, tmp_path / "out.exr")) == 130
    capsys.readouterr()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "out.partial.exr"]
    assert fray.Image.load(tmp_path / "out.partial.exr").metadata["rows_done"] == 2


def test_ctrl_c_in_the_first_band_writes_nothing(capsys, tmp_path, monkeypatch):
    import fray.engine.renderer as renderer

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(renderer, "render_band", interrupted)
    scene = write(tmp_path, "good.py", scene_text())
    (tmp_path / "out.exr").write_bytes(PRECIOUS)
    assert main(args(scene, tmp_path / "out.exr")) == 130
    assert "nothing written" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.py", "out.exr"]
    assert (tmp_path / "out.exr").read_bytes() == PRECIOUS


def test_ctrl_c_inside_scene_function(capsys, tmp_path):
    scene = write(tmp_path, "slow.py", "def scene():\n    raise KeyboardInterrupt\n")
    assert main(args(scene, tmp_path / "out.exr")) == 130
    err = capsys.readouterr().err
    assert "while loading the scene" in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["slow.py"]


# -- fray info and fray scenes on broken files --------------------------------------------------


def _good_exr(path):
    write_exr(path, {"R": np.random.default_rng(1).random((64, 64), dtype=np.float32)})
    return path.read_bytes()


@pytest.mark.parametrize("damage", ["truncated", "empty", "text", "header"])
def test_info_on_a_damaged_exr(capfd, tmp_path, damage):
    data = _good_exr(tmp_path / "good.exr")
    bad = tmp_path / "bad.exr"
    bad.write_bytes({"truncated": data[: len(data) // 2], "empty": b"", "text": b"hello",
                     "header": data[:8] + bytes(64) + data[72:]}[damage])
    assert main(["info", str(bad)]) == 2
    out, err = capfd.readouterr()
    msg = one_error_line(err)
    assert str(bad) in msg and ("corrupt" in msg or "not an OpenEXR" in msg)


def test_info_on_a_file_name_that_is_not_utf8(capsys, tmp_path):
    path = tmp_path / os.fsdecode(b"r\xe9nder.exr")
    _good_exr(path)
    assert main(["info", str(path)]) == 0
    assert "r\\udce9nder.exr" in capsys.readouterr().out  # the byte, escaped


@pytest.mark.parametrize("what", ["missing", "folder"])
def test_info_on_something_else(capsys, tmp_path, what):
    target = tmp_path / ("x.exr" if what == "missing" else "")
    assert main(["info", str(target)]) == 2
    assert str(target) in one_error_line(capsys.readouterr().err)


def test_scenes_with_odd_modules(capsys, tmp_path, monkeypatch):
    (tmp_path / "fine.py").write_text('"""A fine scene."""\ndef scene():\n    pass\n')
    (tmp_path / "binary.py").write_bytes(b"\xff\xfe\x00garbage")
    (tmp_path / os.fsdecode(b"odd\xff.py")).write_text('"""Odd."""\ndef scene():\n    pass\n')
    (tmp_path / "folder.py").mkdir()
    (tmp_path / "with space.py").write_text("'''Spaced.'''\ndef scene():\n    pass\n")
    (tmp_path / "image_only.py").write_text('"""Not a scene."""\ndef image():\n    pass\n')
    monkeypatch.setenv("FRAY_SCENES", str(tmp_path))
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [ln.split()[0] for ln in lines]
    assert names == ["binary", "fine", "with"]
    assert "cannot be parsed" in lines[0] and "A fine scene." in lines[1]


# -- the error path itself ------------------------------------------------------------------------


def test_debug_shows_the_traceback(capsys, tmp_path):
    scene = write(tmp_path, "bad.py", "def scene():\n    return 1 / 0\n")
    assert main(["render", str(scene), "--debug", "-o", str(tmp_path / "o.exr")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "ZeroDivisionError" in err
    assert err.strip().splitlines()[-1].startswith("fray: error: ")


def test_fray_debug_environment(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("FRAY_DEBUG", "1")
    assert main(["render", str(tmp_path / "nope.py")]) == 2
    assert "Traceback" in capsys.readouterr().err


def test_numpy_warnings_from_scene_code_stay_quiet(tmp_path):
    scene = write(tmp_path, "warn.py", "import numpy as np\n" + scene_text(
        ambient="tuple(np.nan_to_num(np.float64(0.1) + np.log(np.zeros(3)) * 0, nan=0.1))"))
    res = subprocess.run([sys.executable, "-m", "fray.cli", *args(scene, tmp_path / "o.exr")],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "Warning" not in res.stderr and len(res.stderr.strip().splitlines()) == 1


# -- the fuzzer --------------------------------------------------------------------------------

ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.sampled_from([0, -1, 1e300, -1e300, 1e-300, True, None, "1", "x", (), [1, 2]]),
    st.tuples(st.floats(allow_nan=True, allow_infinity=True), st.floats(-10, 10),
              st.floats(-10, 10)),
)


def _builders():
    from fray.geometry.primitives import sphere

    def scene_with(**kw):
        defaults = {"camera": fray.look_at((0, 1, 4), (0, 0.4, 0))}
        return fray.Scene(**{**defaults, **kw})

    def obj(material):
        return [fray.obj(sphere((0, 0.5, 0), 0.5), material)]

    light = fray.point_light((2, 4, 3), intensity=20.0)
    return {
        "Material": lambda f, v: scene_with(objects=obj(fray.Material(**{f: v})),
                                            lights=[light]),
        "point_light": lambda f, v: scene_with(
            objects=obj(fray.matte()),
            lights=[fray.point_light(**{"position": (2, 4, 3), f: v})]),
        "sphere_light": lambda f, v: scene_with(
            objects=obj(fray.matte()),
            lights=[fray.sphere_light(**{"center": (2, 4, 3), "radius": 0.5, "samples": 2,
                                         f: v})]),
        "rect_light": lambda f, v: scene_with(
            objects=obj(fray.matte()),
            lights=[fray.rect_light(**{"corner": (0, 3, 0), "edge1": (1, 0, 0),
                                       "edge2": (0, 0, 1), "samples": 2, f: v})]),
        "directional_light": lambda f, v: scene_with(
            objects=obj(fray.matte()),
            lights=[fray.directional_light(**{"direction": (0, -1, 0), f: v})]),
        "Camera": lambda f, v: fray.Scene(
            camera=fray.Camera(**{"eye": (0, 1, 4), "target": (0, 0.4, 0), f: v}),
            objects=obj(fray.matte()), lights=[light]),
        "look_at": lambda f, v: fray.Scene(
            camera=fray.look_at(**{"eye": (0, 1, 4), f: v}), objects=obj(fray.matte()),
            lights=[light]),
        "Sky": lambda f, v: scene_with(objects=obj(fray.matte()),
                                       background=fray.Sky(**{f: v})),
        "Scene": lambda f, v: scene_with(objects=obj(fray.matte()), lights=[light],
                                         **{f: v}),
    }


FIELDS = {
    "Material": ["color", "diffuse", "specular", "shininess", "reflection", "metallic",
                 "transmission", "ior", "ambient", "emission"],
    "point_light": ["position", "color", "intensity"],
    "sphere_light": ["center", "radius", "color", "intensity", "samples"],
    "rect_light": ["corner", "edge1", "edge2", "color", "intensity", "samples"],
    "directional_light": ["direction", "color", "intensity"],
    "Camera": ["eye", "target", "up", "fov"],
    "look_at": ["eye", "target", "up", "fov"],
    "Sky": ["horizon", "zenith"],
    "Scene": ["ambient", "max_depth", "background"],
}


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_fuzz_public_constructors(data):
    """Each random value is refused with TypeError/ValueError or renders finite pixels."""
    kind = data.draw(st.sampled_from(sorted(FIELDS)))
    field = data.draw(st.sampled_from(FIELDS[kind]))
    value = data.draw(ANY)
    try:
        scene = _builders()[kind](field, value)
    except (TypeError, ValueError) as e:
        assert str(e)
        return
    img = fray.render(scene, 8, 6)
    assert np.all(np.isfinite(img.beauty)), (kind, field, value)
    assert np.all(img.beauty >= 0), (kind, field, value)


OPTION_VALUES = st.one_of(
    st.sampled_from(["0", "-1", "1", "3", "nan", "inf", "-inf", "1e400", "2.5", "", "x", "-",
                     str(2**64), str(2**63), "0x10", " 4", "٣"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(2**70), 2**70).map(str),
    st.text(max_size=40),
)
SMALL = st.sampled_from(["8", "6", "1", "0", "-2", "x", "nan", "1e9", str(10**20)])


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(width=SMALL, height=SMALL,
       option=st.sampled_from(["--spp", "--seed", "--exposure", "--threads", "--set"]),
       value=OPTION_VALUES)
def test_fuzz_render_options(capsys, tmp_path_factory, width, height, option, value):
    """`fray render` with random option values: exit 0 with finite pixels, or 2 with one line."""
    folder = tmp_path_factory.mktemp("fuzz")
    scene = write(folder, "good.py", scene_text())
    out = folder / "out.exr"
    if option == "--spp" and value.lstrip("+").isdigit() and int(value) > 4:
        value = "4"  # large spp is tested for refusal above; here it would only be slow
    extra = ["--set", f"x={value}"] if option == "--set" else [f"{option}={value}"]
    argv = ["render", str(scene), "-o", str(out), "-W", width, "-H", height, "--quiet", *extra]
    rc = main(argv)
    err = capsys.readouterr().err
    if rc == 0:
        img = fray.Image.load(out)
        assert np.all(np.isfinite(img.beauty)) and img.width * img.height <= 8 * 8
    else:
        assert rc == 2
        one_error_line(err)
        assert sorted(p.name for p in folder.iterdir()) == ["good.py"]


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(name=st.text(max_size=300).filter(lambda n: ".." not in n))  # stay in the folder
def test_fuzz_output_names(capsys, tmp_path_factory, name):
    """Any output name inside a folder: rendered there, or one error line and no file."""
    folder = tmp_path_factory.mktemp("names")
    scene = write(folder, "good.py", scene_text())
    rc = main(["render", str(scene), "-o", str(folder) + os.sep + name + ".exr",
               "-W", "4", "-H", "3", "--quiet"])
    err = capsys.readouterr().err
    made = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.name != "good.py")
    if rc == 0:
        assert len(made) == 2 and not any(".tmp-" in m for m in made), made
    else:
        assert rc == 2, err
        one_error_line(err)
        assert made == []


# -- what the build and the Python API refuse (issue 11's last cases) ----------------------


def _objects_scene(objects):
    return ("import fray\n"
            "from fray.geometry.primitives import plane, sphere\n\n\n"
            "def scene():\n"
            "    return fray.Scene(camera=fray.look_at((0, 1, 4), (0, 0.4, 0), fov=40),\n"
            f"                      objects=[{objects}],\n"
            "                      lights=[fray.point_light((2, 4, 3), intensity=20.0)])\n")


def test_object_without_a_material_names_it(capsys, tmp_path):
    scene = write(tmp_path, "nomat.py", _objects_scene(
        "fray.Object(sphere((0, 0.5, 0), 0.5), None, name='ball')"))
    assert main(args(scene, tmp_path / "out.exr")) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "ball" in line and "fray.Material" in line and "NoneType" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nomat.py"]


@pytest.mark.parametrize("size", ["1e19", "1e39"])
def test_far_geometry_is_refused_not_lost(capsys, tmp_path, size):
    scene = write(tmp_path, "far.py", _objects_scene(
        "fray.obj(sphere((0, 0.5, 0), 0.5), fray.matte()), "
        f"fray.obj(plane((0, 1, 0), -1.0, size={size}), fray.matte(), name='floor')"))
    assert main(args(scene, tmp_path / "out.exr")) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "floor" in line and "beyond fray's range" in line and "fray.shapes.plane" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.py"]


@pytest.mark.parametrize("seed", [2**64, -1, 1.5])
def test_render_api_refuses_a_seed_it_cannot_hash(seed):
    from fray.scene.loader import load_scene

    scene, _ = load_scene("showcase")
    with pytest.raises(ValueError, match="seed"):
        fray.render(scene, 8, 6, seed=seed)

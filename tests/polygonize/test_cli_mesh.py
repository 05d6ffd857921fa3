"""`fray mesh` and `fray particles`: files written, bad input on the one error line."""

import numpy as np

from fray.cli import main
from fray.io.meshfiles import read_mesh, read_ply

FIELD = '''
import fray

def field(r=1.0):
    return fray.fields.sphere((0, 0, 0), r)
'''
EMPTY = '''
import fray

def field(bounded=True):
    f = lambda x, y, z: x * x + y * y + z * z + 1.0  # noqa: E731
    return fray.fields.Field(f, bounds=((-1, -1, -1), (1, 1, 1)) if bounded else None)
'''


def test_mesh_and_particles_commands(tmp_path, capsys):
    mod = tmp_path / "ball.py"
    mod.write_text(FIELD)
    out = tmp_path / "ball.obj"
    assert main(["mesh", str(mod), "-o", str(out), "--resolution", "16", "--quiet",
                 "--set", "r=0.5"]) == 0
    m = read_mesh(out)
    assert abs(m.volume() / (4 / 3 * np.pi * 0.125) - 1) < 0.05
    assert "vertices" in capsys.readouterr().err
    glb = tmp_path / "ball.glb"
    assert main(["mesh", str(mod), "-o", str(glb), "--depth", "4", "--method", "dual",
                 "--quiet", "--set", "r=0.5"]) == 0
    g = read_mesh(glb)
    assert abs(g.volume() / (4 / 3 * np.pi * 0.125) - 1) < 0.05
    assert np.abs(np.linalg.norm(g.vertices, axis=1) - 0.5).max() < 1e-6  # float32
    pts = tmp_path / "p.ply"
    assert main(["particles", str(mod), "-o", str(pts), "-n", "50", "--iterations", "20",
                 "--quiet"]) == 0
    v, f, n = read_ply(pts)
    assert v.shape == (50, 3) and len(f) == 0
    assert np.abs(np.linalg.norm(v, axis=1) - 1.0).max() < 1e-5


def test_bad_input_fails_on_one_line(tmp_path, capsys):
    mod = tmp_path / "ball.py"
    mod.write_text(FIELD)
    assert main(["mesh", str(mod), "-o", str(tmp_path / "none" / "x.ply")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["mesh", str(mod), "-o", str(tmp_path / "x.stl")]) == 2
    assert ".obj, .ply or .glb" in capsys.readouterr().err
    assert main(["mesh", str(mod), "-o", str(tmp_path / "x.ply"), "--depth", "30"]) == 2
    assert "depth must be in 0..19" in capsys.readouterr().err


def test_no_surface_writes_an_empty_mesh_with_a_warning(tmp_path, capsys):
    mod = tmp_path / "empty.py"
    mod.write_text(EMPTY)
    out = tmp_path / "e.ply"
    assert main(["mesh", str(mod), "-o", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "warning: field" in err and "no surface" in err
    v, f, _ = read_ply(out)
    assert len(v) == 0 and len(f) == 0
    # without a box, interval arithmetic proves the field empty first: a clear error
    assert main(["mesh", str(mod), "-o", str(out), "--quiet", "--set", "bounded=False"]) == 2
    assert "empty" in capsys.readouterr().err


def test_the_method_choices_are_the_polygonizer_methods():
    from fray.cli import _parser
    from fray.polygonize import METHODS

    sub = next(a for a in _parser()._actions if a.dest == "command")
    method = next(a for a in sub.choices["mesh"]._actions if a.dest == "method")
    assert tuple(method.choices) == METHODS

"""fray.geometry's submodules are reachable from a bare `import fray` (loaded on use)."""

import subprocess
import sys


def test_submodules_reachable_after_import_fray():
    code = ("import sys, fray\n"
            "assert 'fray.geometry.surfaces' not in sys.modules\n"
            "g = fray.geometry\n"
            "assert g.primitives.sphere and g.surfaces.revol and g.curves.catrom\n"
            "assert g.tessellate.tessellate and g.combine.sierpinski\n"
            "assert g.Curve is g.curves.Curve and g.Surface is g.surfaces.Surface\n")
    subprocess.run([sys.executable, "-c", code], check=True)

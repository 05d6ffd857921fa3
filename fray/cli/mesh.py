"""`fray mesh` and `fray particles`: implicit surfaces to polygons and points."""

from __future__ import annotations

import os
import sys

from .common import CliError, output, output_path, positive, seed


def _mesh_output(args, path, default_ext):
    """The mesh file, checked (format, folder) before any work."""
    from ..io.meshfiles import FORMATS

    return output_path(args.output, f"{path.stem}{default_ext}", FORMATS,
                       "an .obj, .ply or .glb file")


def _mesh_parser(sub, debug):
    m = sub.add_parser("mesh", help="polygonize a scene's implicit objects (or a module's "
                       "field()) to an OBJ, binary PLY or glTF (.glb) mesh", parents=[debug])
    m.add_argument("scene", help="a scene module (its implicit objects) or a module defining "
                   "field(**params) -> a function of (x, y, z)")
    m.add_argument("-o", "--output", type=output,
                   help="output .ply, .obj or .glb (default: renders/<scene>.ply)")
    size = m.add_mutually_exclusive_group()
    size.add_argument("--depth", type=positive(int), help="octree depth (default 7)")
    size.add_argument("--resolution", type=positive(int),
                      help="leaf cells along the box's longest side (rounded up to 2^depth)")
    # the names of polygonize.METHODS (a test keeps them in step; importing it here
    # would load the polygonizer's kernels for every fray command)
    m.add_argument("--method", choices=("tetra", "cubes", "dual"), default="tetra",
                   help="polygonizer: the paper's marching tetrahedra (default), marching "
                   "cubes (fastest, a third of the triangles) or dual contouring (keeps sharp "
                   "CSG edges; may be non-manifold where two sheets share a cell)")
    m.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the module's scene() or field() (repeatable)")
    m.add_argument("--quiet", action="store_true", help="no progress bar")


def _memory_limit():
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2
    except (ValueError, OSError, AttributeError):
        return 8 * 2**30


def _mesh(args):
    """`fray mesh`: polygonize every implicit object, write one mesh with normals."""
    import time

    import numpy as np
    from tqdm import tqdm

    from ..io.meshfiles import write_mesh
    from ..polygonize import PolygonizeError, depth_for, polygonize_tapes
    from ..polygonize.sources import load_fields
    from ..scene.loader import SceneError, parse_sets

    depth = args.depth or (depth_for(args.resolution) if args.resolution else 7)
    t0 = time.perf_counter()
    try:
        fields, path = load_fields(args.scene, parse_sets(args.sets))
        out = _mesh_output(args, path, ".ply")
        verts, faces, normals, cells = [], [], [], 0
        # levels 2..depth (tetra), or 2..depth-1 and the leaf stage (cubes, dual)
        bar = tqdm(total=len(fields) * (depth - min(2, depth) + 1), desc="octree levels",
                   unit="level", disable=args.quiet, file=sys.stderr)
        with bar:
            for name, tape, gtape, bounds in fields:
                bar.set_postfix_str(name)
                poly = polygonize_tapes(tape, gtape, bounds, depth, args.method,
                                        max_bytes=_memory_limit(), name=name,
                                        progress=lambda lv: bar.update(1))
                if poly.is_empty:
                    print(f"fray: warning: {poly.message}", file=sys.stderr)
                faces.append(poly.faces + sum(len(v) for v in verts))
                verts.append(poly.vertices)
                normals.append(poly.normals)
                cells += poly.cells
        v, f, n = np.concatenate(verts), np.concatenate(faces), np.concatenate(normals)
        write_mesh(out, v, f, n)
    except (SceneError, PolygonizeError, OSError, ValueError) as e:
        raise CliError(str(e)) from e
    print(f"{out}: {len(v)} vertices, {len(f)} triangles, depth {depth} ({2**depth}^3), "
          f"{cells} cells, {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    return 0


def _particles_parser(sub, debug):
    m = sub.add_parser("particles", help="spread particles evenly over a scene's implicit "
                       "surfaces (Witkin-Heckbert) and write them as a PLY point cloud",
                       parents=[debug])
    m.add_argument("scene", help="a scene module or a module defining field(**params)")
    m.add_argument("-o", "--output", type=output,
                   help="output .ply (default: renders/<scene>-particles.ply)")
    m.add_argument("-n", "--count", type=positive(int), default=2000,
                   help="number of particles per implicit object (default 2000)")
    m.add_argument("--iterations", type=positive(int), default=200)
    m.add_argument("--seed", type=seed, default=0)
    m.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="pass a parameter to the module's scene() or field() (repeatable)")
    m.add_argument("--quiet", action="store_true", help="no progress bar")


def _particles(args):
    """`fray particles`: Witkin-Heckbert particles on each implicit surface, one PLY."""
    import numpy as np
    from tqdm import tqdm

    from ..io.meshfiles import write_ply
    from ..polygonize import PolygonizeError
    from ..polygonize.particles import spread
    from ..polygonize.sources import load_fields
    from ..scene.loader import SceneError, parse_sets

    try:
        fields, path = load_fields(args.scene, parse_sets(args.sets))
        out = _mesh_output(args, path, ".ply") if args.output else \
            _mesh_output(args, path.with_name(f"{path.stem}-particles"), ".ply")
        if out.suffix.lower() != ".ply":
            raise CliError(f"particles are written as .ply, got {out}")
        pts, nrm = [], []
        with tqdm(total=len(fields) * args.iterations, desc="particles", unit="step",
                  disable=args.quiet, file=sys.stderr) as bar:
            for _name, tape, gtape, bounds in fields:
                res = spread(tape, gtape, bounds, args.count, args.iterations, seed=args.seed,
                             progress=lambda: bar.update(1))
                pts.append(res.points)
                nrm.append(res.normals)
        write_ply(out, np.concatenate(pts), None, np.concatenate(nrm))
    except (SceneError, PolygonizeError, OSError, ValueError) as e:
        raise CliError(str(e)) from e
    print(f"{out}: {sum(len(p) for p in pts)} particles", file=sys.stderr)
    return 0

"""Triangle meshes to and from OBJ, binary PLY and binary glTF (.glb), with per-vertex normals
(and points as PLY).

Small writers and readers of our own rather than trimesh, meshio or pygltflib:
the three formats need ~250 lines, trimesh would re-process the arrays on
load (merging vertices, fixing normals), meshio pulls in more than fray
needs, and a .glb is one JSON header and one binary buffer (pygltflib would
only build that JSON for us).  Files are written through `atomic_write`, so a
failed export leaves no half file.  Readers take what Blender, MeshLab and
fray write: OBJ v/vn/f (any of the v, v/t, v//n, v/t/n forms, negative
indices, polygons fanned into triangles); PLY ascii or binary, any numeric
vertex properties, a face list; glb triangle primitives (every primitive of
every mesh, node transforms ignored).
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from .atomic import atomic_write

__all__ = ["write_mesh", "read_mesh", "write_obj", "write_ply", "write_glb", "read_obj",
           "read_ply", "read_glb", "MeshFileError", "FORMATS"]

FORMATS = (".obj", ".ply", ".glb")
_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
              "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
              "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
              "float64": "f8"}


class MeshFileError(ValueError):
    """A mesh file that cannot be read (bad syntax, unsupported layout)."""


def _format(path) -> str:
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise MeshFileError(f"{path}: mesh files must end in .obj, .ply or .glb, "
                            f"got {ext or 'none'!r}")
    return ext


def write_obj(path, vertices, faces, normals=None) -> Path:
    """Wavefront OBJ: `v`, `vn` lines and 1-based `f v//n` faces."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64) + 1
    with atomic_write(path) as tmp, open(tmp, "w") as out:
        out.write("# written by fray\n")
        np.savetxt(out, v, fmt="v %.9g %.9g %.9g")
        if normals is not None:
            np.savetxt(out, np.asarray(normals, dtype=np.float64), fmt="vn %.6g %.6g %.6g")
            np.savetxt(out, np.repeat(f, 2, axis=1), fmt="f %d//%d %d//%d %d//%d")
        else:
            np.savetxt(out, f, fmt="f %d %d %d")
    return Path(path)


def write_ply(path, vertices, faces=None, normals=None) -> Path:
    """Binary little-endian PLY: float32 x y z (nx ny nz), faces as uchar-counted int32 lists."""
    v = np.asarray(vertices, dtype=np.float64)
    props = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if normals is not None:
        props += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
    rows = np.empty(len(v), dtype=props)
    rows["x"], rows["y"], rows["z"] = v.T
    if normals is not None:
        n = np.asarray(normals, dtype=np.float64)
        rows["nx"], rows["ny"], rows["nz"] = n.T
    head = ["ply", "format binary_little_endian 1.0", "comment written by fray",
            f"element vertex {len(v)}"]
    head += [f"property float {name}" for name, _ in props]
    f = None if faces is None else np.asarray(faces, dtype=np.int64)
    if f is not None:
        head += [f"element face {len(f)}", "property list uchar int vertex_indices"]
    head.append("end_header")
    with atomic_write(path) as tmp, open(tmp, "wb") as out:
        out.write(("\n".join(head) + "\n").encode("ascii"))
        out.write(rows.tobytes())
        if f is not None:
            frows = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
            frows["n"] = 3
            frows["i"] = f
            out.write(frows.tobytes())
    return Path(path)


_GLB_MAGIC, _GLB_JSON, _GLB_BIN = 0x46546C67, 0x4E4F534A, 0x004E4942
_GL_FLOAT, _GL_UINT = 5126, 5125
_GL_INDEX_TYPES = {5121: "<u1", 5123: "<u2", 5125: "<u4"}
_GL_TYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
_GL_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def _pad4(b: bytes, fill: bytes) -> bytes:
    return b + fill * (-len(b) % 4)


def write_glb(path, vertices, faces, normals=None, name="fray mesh") -> Path:
    """Binary glTF 2.0: one mesh, float32 POSITION (with its min/max) and NORMAL, uint32
    indices, in one buffer; an empty mesh gives a scene with no nodes."""
    v = np.asarray(vertices, dtype="<f4").reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    doc = {"asset": {"version": "2.0", "generator": "fray"}, "scene": 0, "scenes": [{}]}
    blobs = []
    if len(f):
        arrays = [("POSITION", v), ("NORMAL", None if normals is None else
                                     np.asarray(normals, dtype="<f4").reshape(-1, 3)),
                  ("indices", f.astype("<u4").ravel())]
        views, accessors, attributes, offset = [], [], {}, 0
        for key, arr in arrays:
            if arr is None:
                continue
            data = arr.tobytes()
            views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data),
                          "target": 34963 if key == "indices" else 34962})
            acc = {"bufferView": len(views) - 1, "count": len(arr),
                   "componentType": _GL_UINT if key == "indices" else _GL_FLOAT,
                   "type": "SCALAR" if key == "indices" else "VEC3"}
            if key == "POSITION":
                acc["min"], acc["max"] = v.min(axis=0).tolist(), v.max(axis=0).tolist()
            accessors.append(acc)
            if key != "indices":
                attributes[key] = len(accessors) - 1
            blobs.append(_pad4(data, b"\0"))
            offset += len(blobs[-1])
        doc.update(scenes=[{"nodes": [0]}], nodes=[{"mesh": 0, "name": name}],
                   meshes=[{"name": name, "primitives": [{
                       "attributes": attributes, "indices": len(accessors) - 1, "mode": 4}]}],
                   accessors=accessors, bufferViews=views, buffers=[{"byteLength": offset}])
    head = _pad4(json.dumps(doc, separators=(",", ":")).encode(), b" ")
    body = b"".join(blobs)
    chunks = struct.pack("<II", len(head), _GLB_JSON) + head
    if body:
        chunks += struct.pack("<II", len(body), _GLB_BIN) + body
    with atomic_write(path) as tmp, open(tmp, "wb") as out:
        out.write(struct.pack("<III", _GLB_MAGIC, 2, 12 + len(chunks)) + chunks)
    return Path(path)


def _glb_accessor(doc, body, i):
    acc = doc["accessors"][i]
    view = doc["bufferViews"][acc["bufferView"]]
    dt = np.dtype(_GL_TYPES[acc["componentType"]])
    width = _GL_WIDTH[acc["type"]]
    stride = view.get("byteStride", dt.itemsize * width)
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    count, size = acc["count"], width * dt.itemsize
    if count and (start < 0 or stride < size or start + (count - 1) * stride + size > len(body)):
        raise ValueError(f"accessor {i} runs past the binary chunk")
    rows = np.lib.stride_tricks.as_strided(np.frombuffer(body, np.uint8, offset=start),
                                           shape=(count, size), strides=(stride, 1))
    return np.ascontiguousarray(rows).view(dt).reshape(count, width)


def read_glb(path):
    """(vertices, faces, normals or None) of a binary glTF: its triangle primitives merged."""
    raw = Path(path).read_bytes()
    if len(raw) < 20 or struct.unpack_from("<I", raw)[0] != _GLB_MAGIC:
        raise MeshFileError(f"{path}: not a binary glTF (.glb) file")
    n, kind = struct.unpack_from("<II", raw, 12)
    if kind != _GLB_JSON:
        raise MeshFileError(f"{path}: glb has no JSON chunk first")
    doc = json.loads(raw[20:20 + n])
    body = raw[20 + n + 8:] if len(raw) > 20 + n + 8 else b""
    verts, faces, norms = [], [], []
    try:
        for mesh in doc.get("meshes", []):
            for prim in mesh["primitives"]:
                if prim.get("mode", 4) != 4:
                    raise MeshFileError(f"{path}: only triangle primitives are read")
                v = _glb_accessor(doc, body, prim["attributes"]["POSITION"]).astype(np.float64)
                if "indices" in prim:
                    f = _glb_accessor(doc, body, prim["indices"]).astype(np.int64).reshape(-1, 3)
                else:
                    f = np.arange(len(v)).reshape(-1, 3)
                nrm = prim["attributes"].get("NORMAL")
                norms.append(None if nrm is None else _glb_accessor(doc, body, nrm))
                faces.append(f + sum(len(x) for x in verts))
                verts.append(v)
    except (KeyError, IndexError, ValueError, TypeError) as e:
        raise MeshFileError(f"{path}: cannot read the glb's mesh: {e}") from None
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), None
    normals = None if any(x is None for x in norms) else np.concatenate(norms).astype(np.float64)
    return np.concatenate(verts), np.concatenate(faces), normals


_WRITERS = {".obj": write_obj, ".ply": write_ply, ".glb": write_glb}


def write_mesh(path, vertices, faces, normals=None) -> Path:
    """OBJ, PLY or glb by the file's extension."""
    return _WRITERS[_format(path)](path, vertices, faces, normals)


def _fan(polys):
    """Triangles of polygons (fans); an (m, 3) array passes through."""
    if isinstance(polys, np.ndarray):
        return polys
    tris = []
    for p in polys:
        tris.extend((p[0], p[i], p[i + 1]) for i in range(1, len(p) - 1))
    return tris


def read_obj(path):
    """(vertices, faces, normals or None) of an OBJ file; normals per vertex if unambiguous."""
    verts, norms, polys, pnorms = [], [], [], []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            parts = line.split()
            if not parts:
                continue
            try:
                if parts[0] == "v":
                    verts.append([float(t) for t in parts[1:4]])
                elif parts[0] == "vn":
                    norms.append([float(t) for t in parts[1:4]])
                elif parts[0] == "f":
                    refs = [t.split("/") for t in parts[1:]]
                    nv = len(verts)
                    polys.append([int(r[0]) - 1 if int(r[0]) > 0 else nv + int(r[0])
                                  for r in refs])
                    if all(len(r) == 3 and r[2] for r in refs):
                        nn = len(norms)
                        pnorms.append([int(r[2]) - 1 if int(r[2]) > 0 else nn + int(r[2])
                                       for r in refs])
                    else:
                        pnorms.append(None)
            except (ValueError, IndexError):
                raise MeshFileError(f"{path}:{lineno}: cannot read {line.strip()!r}") from None
    v = np.array(verts, dtype=np.float64).reshape(-1, 3)
    f = np.array(_fan(polys), dtype=np.int64).reshape(-1, 3)
    normals = None
    if norms and all(p is not None for p in pnorms):
        n = np.array(norms, dtype=np.float64)
        per = np.full((len(v), 3), np.nan)
        for p, q in zip(polys, pnorms, strict=True):
            per[p] = n[q]
        if np.isfinite(per).all():
            normals = per
    return v, f, normals


def _ply_header(fh, path):
    if fh.readline().strip() != b"ply":
        raise MeshFileError(f"{path}: not a PLY file")
    fmt, elements = None, []
    while True:
        line = fh.readline()
        if not line:
            raise MeshFileError(f"{path}: PLY header has no end_header")
        t = line.decode("ascii", "replace").split()
        if not t or t[0] in ("comment", "obj_info"):
            continue
        if t[0] == "end_header":
            return fmt, elements
        if t[0] == "format":
            fmt = t[1]
        elif t[0] == "element":
            elements.append((t[1], int(t[2]), []))
        elif t[0] == "property" and elements:
            elements[-1][2].append(t[1:])


def read_ply(path):
    """(vertices, faces, normals or None) of an ascii or binary PLY file."""
    with open(path, "rb") as fh:
        fmt, elements = _ply_header(fh, path)
        if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
            raise MeshFileError(f"{path}: unknown PLY format {fmt!r}")
        end = ">" if fmt == "binary_big_endian" else "<"
        data = {}
        for name, count, props in elements:
            lists = [p for p in props if p[0] == "list"]
            try:
                if fmt == "ascii":
                    data[name] = _ply_ascii(fh, count, props)
                elif not lists:
                    dt = np.dtype([(p[1], end + _PLY_TYPES[p[0]]) for p in props])
                    data[name] = np.frombuffer(fh.read(dt.itemsize * count), dtype=dt, count=count)
                else:
                    data[name] = _ply_binary_lists(fh, count, props, end)
            except (KeyError, ValueError) as e:
                raise MeshFileError(f"{path}: cannot read PLY element {name!r}: {e}") from None
    vert = data.get("vertex")
    if vert is None:
        raise MeshFileError(f"{path}: PLY file has no vertex element")
    v = np.stack([np.asarray(vert[c], dtype=np.float64) for c in "xyz"], -1)
    normals = None
    if all(c in vert.dtype.names for c in ("nx", "ny", "nz")):
        normals = np.stack([np.asarray(vert[c], dtype=np.float64) for c in ("nx", "ny", "nz")],
                           -1)
    f = np.array(_fan(data.get("face", [])), dtype=np.int64).reshape(-1, 3)
    return v, f, normals


def _ply_ascii(fh, count, props):
    if any(p[0] == "list" for p in props):
        return [[int(t) for t in fh.readline().split()[1:]] for _ in range(count)]
    rows = np.loadtxt(fh, max_rows=count, ndmin=2) if count else np.zeros((0, len(props)))
    dt = np.dtype([(p[1], "f8") for p in props])
    out = np.empty(count, dtype=dt)
    for i, p in enumerate(props):
        out[p[1]] = rows[:, i]
    return out


def _ply_binary_lists(fh, count, props, end):
    """Face lists (the only list element meshes use): the common all-triangles case is one read."""
    if len(props) != 1:
        raise ValueError("only a single list property per element is supported")
    _, ct, it, _ = props[0]
    cdt, idt = np.dtype(end + _PLY_TYPES[ct]), np.dtype(end + _PLY_TYPES[it])
    rest = fh.read()
    tri = np.dtype([("n", cdt), ("i", idt, (3,))])
    if len(rest) >= tri.itemsize * count:
        rows = np.frombuffer(rest, dtype=tri, count=count)
        if (rows["n"] == 3).all():
            return rows["i"].astype(np.int64)
    polys, off = [], 0
    for _ in range(count):
        n = int(np.frombuffer(rest, cdt, 1, off)[0])
        off += cdt.itemsize
        polys.append(np.frombuffer(rest, idt, n, off).tolist())
        off += idt.itemsize * n
    return polys


_READERS = {".obj": read_obj, ".ply": read_ply, ".glb": read_glb}


def read_mesh(path, name=None):
    """A fray.Mesh from an OBJ, PLY or glb file (its normals kept when the file has them)."""
    from fray.geometry.mesh import Mesh

    v, f, n = _READERS[_format(path)](path)
    if n is not None and not (np.linalg.norm(n, axis=1) > 0).all():
        n = None
    if f.size and (f.max() >= len(v) or f.min() < 0):
        raise MeshFileError(f"{path}: a face refers to a vertex that does not exist")
    return Mesh(v, f.astype(np.int32), n, name=name or Path(path).stem)


"""Immutable triangle meshes.

A `Mesh` is validated once, on construction, so that everything downstream (the
Embree accelerator, the shading kernels) can trust its arrays: finite float64
vertices, in-range contiguous int32 faces, unit normals. Arrays are read-only, so a
mesh can be shared between scenes and threads without copies.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["Mesh"]

# The slots a lazy sum (`Mesh.__add__`) fills in on first use.
_LAZY = ("_vertices", "_faces", "_normals", "_uv", "_name")


def _is_forced(m) -> bool:
    try:
        object.__getattribute__(m, "_vertices")
        return True
    except AttributeError:
        return False


# Vertices that no face touches (or whose faces are all degenerate) get this normal.
_FALLBACK_NORMAL = np.array([0.0, 1.0, 0.0])


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    if a.flags.writeable:
        a.flags.writeable = False
    return a


class Mesh:
    """A triangle mesh: vertices (n, 3), faces (m, 3), optional per-vertex normals and uv.

    Faces wind counter-clockwise seen from outside, so ``cross(v1 - v0, v2 - v0)`` points
    outward. ``normals`` given here are normalised; when omitted, shading uses
    area-weighted `vertex_normals`.
    """

    __slots__ = ("_vertices", "_faces", "_normals", "_uv", "_name", "_vertex_normals",
                 "_parts", "_n_parts")

    def __init__(
        self,
        vertices,
        faces,
        normals=None,
        uv=None,
        name: str | None = None,
    ) -> None:
        label = f"mesh {name!r}" if name is not None else "mesh (unnamed)"
        v = np.asarray(vertices)
        f = np.asarray(faces)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"{label}: vertices must have shape (n, 3), got {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"{label}: faces must have shape (m, 3), got {f.shape}")
        if v.shape[0] == 0:
            raise ValueError(f"{label}: empty mesh (no vertices)")
        if f.shape[0] == 0:
            raise ValueError(f"{label}: empty mesh (no faces)")
        if not (np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)):
            raise ValueError(f"{label}: vertices must be numeric, got dtype {v.dtype}")
        v = v.astype(np.float64)
        bad = ~np.isfinite(v).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"{label}: vertex {i} is not finite ({v[i].tolist()}); "
                f"{int(bad.sum())} non-finite vertices in all"
            )
        if not np.issubdtype(f.dtype, np.integer):
            raise ValueError(f"{label}: faces must be integers, got dtype {f.dtype}")
        n = v.shape[0]
        bad = ((f < 0) | (f >= n)).any(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"{label}: face {i} has a vertex index out of range {f[i].tolist()} "
                f"(mesh has {n} vertices, valid indices 0..{n - 1})"
            )
        if normals is not None:
            normals = self._check_per_vertex(label, "normals", normals, n, 3)
            length = np.linalg.norm(normals, axis=1)
            bad = ~(length > 0)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise ValueError(f"{label}: normal {i} has zero length")
            normals = _frozen(normals / length[:, None])
        if uv is not None:
            uv = _frozen(self._check_per_vertex(label, "uv", uv, n, 2))
        set_ = object.__setattr__
        set_(self, "_vertices", _frozen(v))
        set_(self, "_faces", _frozen(f.astype(np.int32)))
        set_(self, "_normals", normals)
        set_(self, "_uv", uv)
        set_(self, "_name", name)
        set_(self, "_vertex_normals", None)

    @staticmethod
    def _check_per_vertex(label: str, what: str, a, n: int, k: int) -> np.ndarray:
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (n, k):
            raise ValueError(f"{label}: {what} must have shape ({n}, {k}), got {a.shape}")
        bad = ~np.isfinite(a).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{label}: {what}[{i}] is not finite ({a[i].tolist()})")
        return a

    def __setattr__(self, key, value):
        raise AttributeError("Mesh is immutable; build a new one")

    def __delattr__(self, key):
        raise AttributeError("Mesh is immutable; build a new one")

    # -- data ------------------------------------------------------------------------

    @property
    def vertices(self) -> np.ndarray:
        """Read-only float64 (n, 3)."""
        return self._vertices

    @property
    def faces(self) -> np.ndarray:
        """Read-only C-contiguous int32 (m, 3)."""
        return self._faces

    @property
    def normals(self) -> np.ndarray | None:
        """Per-vertex unit normals as given, or None."""
        return self._normals

    @property
    def uv(self) -> np.ndarray | None:
        """Per-vertex texture coordinates (n, 2), or None."""
        return self._uv

    @property
    def name(self) -> str | None:
        return self._name

    @property
    def n_vertices(self) -> int:
        return self._vertices.shape[0]

    @property
    def n_faces(self) -> int:
        return self._faces.shape[0]

    def __len__(self) -> int:
        return self.n_faces

    def __repr__(self) -> str:
        extras = "".join(
            s for s, a in ((", normals", self._normals), (", uv", self._uv)) if a is not None
        )
        return (
            f"Mesh(name={self._name!r}, {self.n_vertices} vertices, "
            f"{self.n_faces} faces{extras})"
        )

    # -- derived quantities ----------------------------------------------------------

    def _corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v, f = self._vertices, self._faces
        return v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]

    def face_normals(self) -> np.ndarray:
        """Unnormalised face normals ``cross(v1 - v0, v2 - v0)``: length is twice the area."""
        a, b, c = self._corners()
        return np.cross(b - a, c - a)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds (lo, hi) of the vertices."""
        return self._vertices.min(axis=0), self._vertices.max(axis=0)

    def area(self) -> float:
        """Total surface area."""
        return float(0.5 * np.linalg.norm(self.face_normals(), axis=1).sum())

    def volume(self) -> float:
        """Signed enclosed volume by the divergence theorem (positive for outward winding).

        Only meaningful for closed meshes; translation-invariant because it is taken
        about the bounds centre (which also keeps it accurate far from the origin).
        """
        lo, hi = self.bounds()
        v = self._vertices - 0.5 * (lo + hi)
        f = self._faces
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)

    def vertex_normals(self) -> np.ndarray:
        """Area-weighted per-vertex unit normals (computed once, then cached).

        Vertices touched by no non-degenerate face get (0, 1, 0).
        """
        if self._vertex_normals is not None:
            return self._vertex_normals
        fn = self.face_normals()  # area weighting comes free: |fn| = 2 * area
        idx = self._faces.ravel()
        n = self.n_vertices
        acc = np.empty((n, 3))
        for k in range(3):  # three bincounts, one per axis: no per-vertex loop
            acc[:, k] = np.bincount(idx, weights=np.repeat(fn[:, k], 3), minlength=n)
        length = np.linalg.norm(acc, axis=1)
        ok = length > 1e-300
        out = np.empty_like(acc)
        out[ok] = acc[ok] / length[ok, None]
        out[~ok] = _FALLBACK_NORMAL
        out = _frozen(out)
        object.__setattr__(self, "_vertex_normals", out)
        return out

    def shading_normals(self) -> np.ndarray:
        """The normals to interpolate for shading: the given ones, else `vertex_normals`."""
        return self._normals if self._normals is not None else self.vertex_normals()

    # -- building new meshes ---------------------------------------------------------

    def transformed(self, matrix, name: str | None = None) -> Mesh:
        """This mesh under an affine 4x4 matrix (column vectors: ``p' = M @ [p, 1]``).

        Normals go by the inverse transpose and are renormalised. A mirroring matrix
        (negative determinant) also reverses the winding so faces stay outward.
        """
        m = np.asarray(matrix, dtype=np.float64)
        label = f"mesh {self._name!r}" if self._name is not None else "mesh (unnamed)"
        if m.shape != (4, 4):
            raise ValueError(f"{label}: transform must be a 4x4 matrix, got {m.shape}")
        if not np.isfinite(m).all():
            raise ValueError(f"{label}: transform has non-finite entries")
        if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-12):
            raise ValueError(f"{label}: transform must be affine (last row 0 0 0 1)")
        lin, shift = m[:3, :3], m[:3, 3]
        det = np.linalg.det(lin)
        if not abs(det) > 1e-300:
            raise ValueError(f"{label}: transform is singular")
        vertices = self._vertices @ lin.T + shift
        normals = None
        if self._normals is not None:
            normals = self._normals @ np.linalg.inv(lin)  # == (inv(lin).T @ n.T).T
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        faces = self._faces[:, [0, 2, 1]] if det < 0 else self._faces
        return Mesh(vertices, faces, normals, self._uv, self._name if name is None else name)

    @staticmethod
    def concat(*meshes: Mesh | Iterable[Mesh], name: str | None = None) -> Mesh:
        """One mesh holding all of ``meshes`` (passed as arguments or one iterable).

        If some meshes have normals, the others contribute their `vertex_normals`; if
        some have uv, the others contribute zeros.
        """
        if len(meshes) == 1 and not isinstance(meshes[0], Mesh):
            meshes = tuple(meshes[0])
        if not meshes:
            raise ValueError("Mesh.concat: no meshes (an empty mesh is not allowed)")
        for m in meshes:
            if not isinstance(m, Mesh):
                raise TypeError(f"Mesh.concat: expected Mesh, got {type(m).__name__}")
        if len(meshes) == 1 and name is None:
            return meshes[0]
        offsets = np.cumsum([0] + [m.n_vertices for m in meshes[:-1]])
        vertices = np.concatenate([m._vertices for m in meshes])
        faces = np.concatenate(
            [m._faces.astype(np.int64) + o for m, o in zip(meshes, offsets, strict=True)]
        )
        if faces.size and faces.max() > np.iinfo(np.int32).max:
            raise ValueError("Mesh.concat: too many vertices for int32 face indices")
        normals = None
        if any(m._normals is not None for m in meshes):
            normals = np.concatenate([m.shading_normals() for m in meshes])
        uv = None
        if any(m._uv is not None for m in meshes):
            uv = np.concatenate(
                [m._uv if m._uv is not None else np.zeros((m.n_vertices, 2)) for m in meshes]
            )
        if name is None:
            names = [m._name for m in meshes if m._name is not None]
            name = "+".join(names) if names else None
        return Mesh(vertices, faces, normals, uv, name)

    def __add__(self, other: Mesh) -> Mesh:
        """A lazy sum: the parts are concatenated once, when the sum's arrays are first
        read, so ``a + b + c + ...`` and ``sum(meshes)`` cost linear time, not quadratic.
        A sum extends its parent's list of parts in place when nobody else has (the
        list is shared, each sum remembers how many parts are its own)."""
        if not isinstance(other, Mesh):
            return NotImplemented
        parts = getattr(self, "_parts", None) if not _is_forced(self) else None
        if parts is not None and len(parts) == self._n_parts:
            parts.append(other)
        else:
            parts = [self, other] if parts is None else parts[:self._n_parts] + [other]
        lazy = object.__new__(Mesh)
        object.__setattr__(lazy, "_parts", parts)
        object.__setattr__(lazy, "_n_parts", len(parts))
        object.__setattr__(lazy, "_vertex_normals", None)
        return lazy

    def __getattr__(self, key):
        """The arrays of a lazy sum, concatenated on first use (slots left unset until
        then land here)."""
        if key not in _LAZY or _is_forced(self) or not hasattr(self, "_n_parts"):
            raise AttributeError(key)
        whole = Mesh.concat(self._parts[:self._n_parts])
        for k in _LAZY:
            object.__setattr__(self, k, object.__getattribute__(whole, k))
        return object.__getattribute__(self, key)

    def __radd__(self, other):
        # `sum(meshes)` starts from 0.
        if isinstance(other, int) and other == 0:
            return self
        return NotImplemented

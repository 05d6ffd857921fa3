"""What `fray mesh` and `fray particles` polygonize: the implicit objects of a scene, or a field.

A scene module gives its implicit objects in world space (their transforms
folded into the field, as the renderer does); a module with a `field()`
function gives that field.
"""

from __future__ import annotations

import numpy as np

__all__ = ["world_fields", "load_fields"]


def world_fields(scene):
    """[(name, value tape, gradient tape, bounds)] of the implicit objects, in world space."""
    from fray.engine.build import world_implicit
    from fray.engine.flatten import walk
    from fray.scene.objects import Implicit
    from fray.shapes import ANALYTIC

    out = []
    for oid, (o, m, _) in enumerate(walk(tuple(scene.objects))):
        shape = o.shape
        if isinstance(shape, ANALYTIC):
            continue
        if isinstance(shape, Implicit) or (callable(shape) and not hasattr(shape, "s_range")):
            imp = shape if isinstance(shape, Implicit) else Implicit(shape)
            surf = world_implicit(imp, np.eye(4) if m is None else m, o.name or f"object {oid}")
            out.append((surf.name, surf.value_tape, surf.grad_tape, (surf.lo, surf.hi)))
    return out


def load_fields(spec, params=None):
    """The fields of a scene module's scene(), or of a module's field(), and the module path."""
    from fray.scene.loader import SceneError, find_scene, load_scene
    from fray.scene.scene import Scene

    find_scene(spec)  # a missing file is an error before anything is imported
    try:
        result, path = load_scene(spec, params, entry="scene")
    except SceneError as e:
        if "defines no scene()" not in str(e):
            raise
        result, path = load_scene(spec, params, entry="field")
    if isinstance(result, Scene):
        fields = world_fields(result)
        if not fields:
            raise SceneError(f"{path}: the scene has no implicit objects to polygonize")
        return fields, path
    if not callable(result):
        raise SceneError(f"{path}: field() returned {type(result).__name__}, expected a "
                         "function of (x, y, z)")
    from fray.expr import compile_tape, gradient
    from fray.fields import derive_bounds
    from fray.polygonize import field_expr

    expr, bounds, name = field_expr(result)
    bounds = bounds if bounds is not None else derive_bounds(expr, name=name)
    return [(name, compile_tape([expr]), compile_tape(gradient(expr)), bounds)], path

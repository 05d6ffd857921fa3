"""The implicit-field library: primitives, CSG, R-functions, blends and deformations.

A field is a function (x, y, z) -> scalar, negative inside.  `Field` wraps one
with what the renderer wants to know (a box around the solid) and operators
(`|`, `&`, `-`, unary `-`), so scenes read like the paper's macros.
Everything also accepts plain functions.
"""

from .blends import (
    blend,
    bump_difference,
    bump_intersection,
    bump_union,
    exp_difference,
    exp_intersection,
    exp_union,
    gauss_difference,
    gauss_intersection,
    gauss_union,
    paper_blend,
    ricci,
    smooth_difference,
    smooth_intersection,
    smooth_union,
)
from .bounds import EmptyFieldError, UnboundedFieldError, derive_bounds, image_bounds
from .csg import (
    complement,
    difference,
    intersection,
    r_difference,
    r_intersection,
    r_union,
    union,
)
from .deform import (
    bend,
    deform,
    displace,
    elongate,
    offset,
    repeat,
    rotate,
    rotation_matrix,
    scale,
    shell,
    taper,
    threshold,
    torsion,
    translate,
    twist,
)
from .field import Bounds, Field, as_field
from .primitives import (
    box,
    capped_cylinder,
    capsule,
    cone,
    cylinder,
    ellipsoid,
    extruded_square,
    infinite_cylinder,
    plane,
    quadric_cylinder,
    slab,
    sphere,
    torus,
)

__all__ = [
    "Field", "Bounds", "as_field",
    # primitives
    "sphere", "box", "cylinder", "infinite_cylinder", "capped_cylinder", "cone", "torus", "plane",
    "capsule", "ellipsoid", "slab", "extruded_square", "quadric_cylinder",
    # CSG and R-functions
    "union", "intersection", "difference", "complement", "r_union", "r_intersection",
    "r_difference",
    # blends
    "paper_blend", "ricci", "blend", "bump_union", "bump_intersection", "bump_difference",
    "gauss_union", "gauss_intersection", "gauss_difference", "smooth_union",
    "smooth_intersection", "smooth_difference", "exp_union", "exp_intersection",
    "exp_difference",
    # deformations
    "translate", "rotate", "rotation_matrix", "scale", "twist", "torsion", "bend", "taper",
    "elongate", "repeat", "shell", "displace", "offset", "threshold", "deform",
    # bounds
    "derive_bounds", "image_bounds", "UnboundedFieldError", "EmptyFieldError",
]

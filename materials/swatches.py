"""A contact sheet of the material library: every material on a sphere over a checker
floor, one small render each, tiled into one labelled image (`fray swatches`)."""

from __future__ import annotations

import numpy as np

import fray
from fray.engine.image import Image
from fray.geometry.primitives import plane, sphere
from fray.textures import checker, color_map

from . import library

__all__ = ["swatch_scene", "sheet", "label_png", "LABEL_PX"]

LABEL_PX = 14  # height of the label strip under each cell

_FLOOR = fray.Material(color=color_map(checker, [(0.0, (0.75, 0.75, 0.75)),
                                                 (1.0, (0.12, 0.12, 0.12))]), name="floor")


def swatch_scene(material):
    """A unit sphere wearing `material` on a checker floor, lit from the upper left."""
    return fray.Scene(
        camera=fray.look_at((0.0, 1.6, 3.6), (0.0, 0.8, 0.0), fov=36),
        objects=[fray.obj(plane(size=60.0), _FLOOR, name="floor"),
                 fray.obj(sphere((0.0, 0.0, 0.0), 0.8, segments=96, rings=48), material,
                          name=material.name or "swatch").translate((0.0, 0.8, 0.0))],
        lights=[fray.point_light((-3.0, 5.0, 4.0), intensity=30.0),
                fray.point_light((4.0, 3.0, 2.0), intensity=8.0)],
        background=fray.Sky((0.8, 0.84, 0.9), (0.3, 0.45, 0.75)),
        ambient=(0.1, 0.1, 0.1), max_depth=4)


def sheet(materials=None, cell=128, spp=2, columns=8, seed=0, progress=None):
    """(Image, names): the materials ({label: Material}, default the whole library as
    'family.Name') rendered cell x cell each, `columns` per row, a black label strip
    under each; names in sheet order, also in the metadata ('swatches')."""
    if materials is None:
        materials = {f"{fam}.{name}": m for fam, ms in library().items()
                     for name, m in ms.items()}
    names = list(materials)
    rows = (len(names) + columns - 1) // columns
    h = cell + LABEL_PX
    beauty = np.zeros((rows * h, columns * cell, 3), dtype=np.float32)
    alpha = np.zeros(beauty.shape[:2], dtype=np.float32)
    nan_hits = 0
    for i, name in enumerate(names):
        img = fray.render(swatch_scene(materials[name]), cell, cell, spp=spp, seed=seed)
        r, c = divmod(i, columns)
        beauty[r * h:r * h + cell, c * cell:(c + 1) * cell] = img.beauty
        alpha[r * h:r * h + cell, c * cell:(c + 1) * cell] = 1.0
        nan_hits += img.metadata.get("texture_nan_hits", 0)
        if progress is not None:
            progress(i + 1, len(names))
    meta = {"renderer": f"fray {fray.__version__}", "swatches": "; ".join(names),
            "swatch_cell": cell, "swatch_columns": columns, "spp": spp,
            "texture_nan_hits": nan_hits}
    return Image(beauty, alpha, {}, meta), names


def label_png(path, names, cell, columns):
    """Write each name into its label strip of the PNG at `path` (Pillow's ImageDraw)."""
    from PIL import Image as PILImage
    from PIL import ImageDraw, ImageFont, PngImagePlugin

    src = PILImage.open(path)
    info = PngImagePlugin.PngInfo()  # keep the metadata text chunks fray wrote
    for k, v in src.info.items():
        if isinstance(v, str):
            info.add_text(k, v)
    im = src.convert("RGB")
    draw = ImageDraw.Draw(im)
    font = ImageFont.load_default()
    for i, name in enumerate(names):
        r, c = divmod(i, columns)
        text = name.split(".", 1)[-1]
        x0, y0 = c * cell + 3, r * (cell + LABEL_PX) + cell + 1
        while text and draw.textlength(text, font=font) > cell - 6:
            text = text[:-1]
        draw.text((x0, y0), text, fill=(235, 235, 235), font=font)
    im.save(path, pnginfo=info)

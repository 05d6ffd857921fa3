"""`fray.show`: a render that builds up in a Jupyter notebook, pass by pass."""

from __future__ import annotations

__all__ = ["show"]


def _ipython_display():
    try:
        from IPython import display
    except ImportError:
        raise ImportError("fray.show needs IPython (pip install ipython) and a notebook to "
                          "show the image in; elsewhere use fray.render(...).save(...)") \
            from None
    return display


def show(scene, width: int = 320, height: int = 240, spp: int = 4, params=None,
         **render_kw):
    """Render `scene` (a fray.Scene, or a scene file's path or bundled name with its
    `params`) progressively into one notebook output: a quarter-size pass first, then
    the full size, then `spp` samples (see `fray.preview.passes`). Returns the final
    fray.Image, which shows itself too (`Image._repr_png_`): assign it, or end the line
    with `;`, for one picture rather than two. Needs IPython."""
    display = _ipython_display()
    from .engine.image import Image as FrayImage
    from .preview.passes import render_passes, upscale
    from .scene.loader import load_scene

    if isinstance(scene, str):
        scene, path = load_scene(scene, params)
        render_kw.setdefault("scene_path", str(path))
    handle = None
    img = None
    for p, img in render_passes(scene, width, height, spp, **render_kw):
        shown = img if p.final else FrayImage(upscale(img.beauty, width, height))
        item = display.Image(data=shown._repr_png_(), format="png")
        if handle is None:
            handle = display.display(item, display_id=True)
        else:
            handle.update(item)
    return img

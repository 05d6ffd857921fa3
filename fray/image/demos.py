"""The image-processing gallery of the README, reproducible:
``python -m fray.image.demos renders/gallery [CACHE]`` renders the scenes it needs, runs each
demo and writes its PNGs, printing the numbers the README quotes.

- filter chain on the showcase render (Gaussian, unsharp, Sobel edges, median, bilateral)
- segmentation of the showcase's cone and torus by HSV hue, scored by object.id IoU
- Heeger–Bergen synthesis from fray's marble (a functional image) and skimage's gravel
- a snake on the bump union rendered without its ground, scored against the A channel
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import fray

from ..io.png import write_png
from .filters import bilateral, gaussian, gradient_magnitude, median, unsharp
from .segment import clean, hue_mask, id_mask, iou
from .snakes import circle_contour, resample, snake
from .synthesis import band_distances, default_levels, synthesize

__all__ = ["marble", "render_scene", "segmentation_demo", "silhouette_distance", "snake_demo"]


def marble(frequency: float = 3.0, turbulence: float = 1.5, octaves: int = 4):
    """A marble as a functional image: sine stripes in x bent by a sum of noise octaves
    (Perlin's classic), veins dark on a warm white."""
    def img(x, y):
        t = 0.0
        for o in range(octaves):
            f = 2.0**o
            t = t + fray.abs(fray.noise(x * 2.0 * f, y * 2.0 * f, 0.5)) / f
        v = 0.5 + 0.5 * fray.sin(frequency * x * np.pi + turbulence * np.pi * t)
        return fray.image.rgb((0.25 + 0.7 * v, 0.22 + 0.66 * v, 0.2 + 0.55 * v))
    return img


def render_scene(name: str, width: int, height: int, spp: int = 4, ground: bool = True):
    """A bundled scene rendered to a fray.Image; `ground=False` drops the studio floor
    (object 0) so the A channel is the objects' silhouette alone."""
    from ..scene.loader import find_scene, load_scene

    scene, _ = load_scene(str(find_scene(name)), {})
    if not ground:
        scene = replace(scene, objects=tuple(scene.objects[1:]))
    return fray.render(scene, width, height, spp=spp, seed=0)


def segmentation_demo(image) -> dict:
    """Cone (orange) and torus (blue) of the showcase by hue; IoU against object.id."""
    out = {}
    for name, hue, oid in (("cone", 0.04, 3), ("torus", 0.6, 4)):
        raw = hue_mask(image.beauty, hue, width=0.06, min_saturation=0.35)
        mask = clean(raw, radius=2, keep_largest=True)
        truth = id_mask(image, oid)
        out[name] = {"raw": raw, "mask": mask, "truth": truth,
                     "iou_raw": iou(raw, truth), "iou": iou(mask, truth)}
    return out


def silhouette_distance(contour, alpha) -> tuple[float, float]:
    """Mean distances in pixels between the contour and the A channel's 0.5 edge: from
    the contour's points to the edge, and from the edge's pixels to the contour (the
    second catches a contour that hugs only part of the edge)."""
    from scipy import ndimage

    inside = np.asarray(alpha) >= 0.5
    edge = inside ^ ndimage.binary_erosion(inside)
    dist = ndimage.distance_transform_edt(~edge)
    pts = resample(np.asarray(contour), 4 * len(contour))
    to_edge = float(np.mean(ndimage.map_coordinates(dist, [pts[:, 1], pts[:, 0]], order=1)))
    ey, ex = np.nonzero(edge)
    back = np.min(np.hypot(ex[:, None] - pts[None, :, 0], ey[:, None] - pts[None, :, 1]), axis=1)
    return to_edge, float(back.mean())


def snake_demo(image, n: int = 160):
    """The snake from a circle around the whole frame, shrunk by a weak balloon onto the
    render's silhouette (colour edges, GVF)."""
    h, w = image.alpha.shape
    init = circle_contour(w / 2, h / 2, 0.48 * min(w, h) + 0.2 * abs(w - h), n)
    init[:, 0] = np.clip(init[:, 0], 2, w - 3)
    init[:, 1] = np.clip(init[:, 1], 2, h - 3)
    contour = snake(image.beauty, init, alpha=0.02, beta=0.02, sigma=1.0, force=2.0,
                    balloon=-0.05)
    return init, contour, silhouette_distance(contour, image.alpha)


def _overlay(rgb, masks_colours):
    out = np.array(rgb, dtype=np.float32)
    for mask, colour in masks_colours:
        out[mask] = 0.5 * out[mask] + 0.5 * np.asarray(colour, np.float32)
    return out


def _draw(rgb, contour, colour):
    """The closed polygon drawn two pixels wide (dense samples along each edge)."""
    out = np.array(rgb, dtype=np.float32)
    h, w = out.shape[:2]
    c = np.vstack([contour, contour[:1]])
    for p, q in zip(c[:-1], c[1:], strict=True):
        for t in np.linspace(0, 1, int(np.hypot(*(q - p))) * 2 + 2):
            x, y = np.floor(p + t * (q - p)).astype(int)
            out[max(y, 0):min(y + 2, h), max(x, 0):min(x + 2, w)] = colour
    return out


def _side_by_side(*imgs):
    h = max(i.shape[0] for i in imgs)
    gap = np.ones((h, 4, 3), np.float32)
    parts = []
    for i in imgs:
        i = np.repeat(i[..., None], 3, axis=2) if i.ndim == 2 else i
        pad = np.ones((h, i.shape[1], 3), np.float32)
        pad[:i.shape[0]] = i
        parts += [pad, gap]
    return np.concatenate(parts[:-1], axis=1)


def _cached(cache, name, *args, **kw):
    """render_scene, kept as an EXR in `cache` (None: always render)."""
    if cache is None:
        return render_scene(name, *args, **kw)
    path = Path(cache) / f"{name}{'' if kw.get('ground', True) else '_alone'}.exr"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        render_scene(name, *args, **kw).save(path, preview=False)
    return fray.Image.load(path)


def gallery(folder: str | Path, cache: str | Path | None = None) -> None:
    """Write every demo's PNG into `folder` and print its numbers (renders kept in
    `cache` if given, so a second run only redoes the processing)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    show = _cached(cache, "showcase", 320, 240, spp=4)
    b = show.beauty
    chain = unsharp(gaussian(b, 1.0), 2.0, 1.0)
    edges = gradient_magnitude(b.mean(axis=2), "scharr")
    edges = np.clip(edges / np.percentile(edges, 99.5), 0, 1) ** 0.5
    write_png(folder / "imageproc_filters.png",
              _side_by_side(b, chain, median(b, 5), bilateral(b, 3.0, 0.08), edges))
    seg = segmentation_demo(show)
    write_png(folder / "imageproc_segment.png", _side_by_side(
        _overlay(b, [(seg["cone"]["raw"], (1, 1, 0)), (seg["torus"]["raw"], (1, 0, 1))]),
        _overlay(b, [(seg["cone"]["mask"], (1, 1, 0)), (seg["torus"]["mask"], (1, 0, 1))]),
        _overlay(b * 0.3, [(seg["cone"]["truth"], (1, 1, 0)),
                           (seg["torus"]["truth"], (1, 0, 1))])))
    for name, s in seg.items():
        print(f"segment {name}: IoU raw {s['iou_raw']:.3f}, cleaned {s['iou']:.3f}")
    sample = fray.image.render_image(marble(), 128, 128, spp=4).beauty
    out = synthesize(sample, 256, 128, seed=1, iterations=5, tileable=True)
    gravel = __import__("skimage.data", fromlist=["gravel"]).gravel()[:128, :128] / 255.0
    gravel = np.asarray(gravel, np.float32) ** 2.2  # sRGB-ish file to linear
    gout = synthesize(gravel, 256, 128, seed=1, iterations=5)
    write_png(folder / "imageproc_synth.png", np.concatenate([
        _side_by_side(sample, np.clip(out, 0, 1)), np.ones((4, 388, 3), np.float32),
        _side_by_side(gravel, np.clip(gout, 0, 1))], axis=0))
    for name, s, o in (("marble", sample, out), ("gravel", gravel, gout)):
        ks = band_distances(o, s, default_levels(s.shape, o.shape))
        print(f"synth {name}: band KS distances max {max(ks):.3f}, mean {np.mean(ks):.3f}")
    obj = _cached(cache, "bump_union", 240, 180, spp=4, ground=False)
    init, contour, dist = snake_demo(obj)
    write_png(folder / "imageproc_snake.png", _side_by_side(
        _draw(_draw(obj.beauty, init, (0.2, 0.4, 1.0)), contour, (1.0, 0.05, 0.05)),
        _draw(np.repeat(obj.alpha[..., None], 3, axis=2) * 0.6, contour, (1.0, 0.05, 0.05))))
    print(f"snake: {len(contour)} points, mean distance contour -> A channel's edge "
          f"{dist[0]:.2f} px, edge -> contour {dist[1]:.2f} px")


if __name__ == "__main__":
    gallery(sys.argv[1] if len(sys.argv) > 1 else "renders/gallery",
            sys.argv[2] if len(sys.argv) > 2 else None)

"""The editor's calls into core marking (smooth, snap, mirror, detect, regions), in one place.

Only adapts: every algorithm is in core.face. A piece core does not have yet makes its action
report that it is unavailable instead of failing.
"""
from __future__ import annotations

import importlib

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine


PALETTE = np.array([[230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48],
                    [145, 30, 180], [70, 240, 240], [240, 50, 230], [210, 245, 60], [250, 190, 212],
                    [0, 128, 128], [220, 190, 255], [170, 110, 40], [255, 250, 200]], np.uint8)


def _core(module: str, name: str):
    try:
        return getattr(importlib.import_module(f"core.face.{module}"), name)
    except (ImportError, AttributeError):
        return None


def available(what: str) -> bool:
    names = {"smooth": ("marking", "smooth_line"), "snap": ("marking", "snap_line"),
             "mirror": ("marking", "mirror_line"), "detect": ("detect", "detect_features")}
    return _core(*names[what]) is not None


def _need(module: str, name: str):
    fn = _core(module, name)
    if fn is None:
        raise ShowFaceError(f"core.face.{module}.{name} is not available in this build")
    return fn


def smoothed_preview(name: str, line: FeatureLine) -> np.ndarray | None:
    """The line the user's points will become when smoothed, to draw while marking."""
    fn = _core("marking", "smooth_line")
    if fn is None or len(line.points) < 3:
        return None
    try:
        return fn(name, line).points
    except ShowFaceError:
        return None


def smooth(name: str, line: FeatureLine) -> FeatureLine:
    return _need("marking", "smooth_line")(name, line)


def mirror(features: FaceFeatures, name: str) -> tuple[str, FeatureLine]:
    return _need("marking", "mirror_line")(features, name)


def detect(image: np.ndarray, *, progress, cancelled) -> FaceFeatures:
    return _need("detect", "detect_features")(image, progress=progress, cancelled=cancelled)


def region_overlay(features: FaceFeatures, size: tuple[int, int], step: int = 2) -> np.ndarray | None:
    """An RGBA picture (1/step of the photo) of the face patches the warp will use, with the
    feature islands brighter; None when the features do not define a face frame yet."""
    from core.face import regions  # noqa: PLC0415

    w, h = size
    xs = (np.arange(0, w, step) + step / 2).astype(np.float64)
    ys = (np.arange(0, h, step) + step / 2).astype(np.float64)
    grid = np.stack(np.meshgrid(xs, ys), -1)
    try:
        labels = regions.patch_labels(features, grid)
    except (ShowFaceError, KeyError, ValueError, IndexError):
        return None
    rgb = PALETTE[labels % len(PALETTE)]
    import cv2  # noqa: PLC0415 - only to fill polygons

    # patches are drawn inside the face outline (its convex hull), islands brighter on top
    alpha = np.zeros(labels.shape, np.uint8)
    outline = features.lines.get("Head")
    face = outline.points if outline is not None and len(outline.points) > 2 else features.all_points()
    if len(face) > 2:
        hull = cv2.convexHull(np.round(face / step).astype(np.int32))
        cv2.fillPoly(alpha, [hull], 80)
    mask = np.zeros(labels.shape, np.uint8)
    for island in regions.islands(features):
        up, low = features.lines[island.upper].points, features.lines[island.lower].points
        poly = np.concatenate([up, low[::-1]]) / step
        cv2.fillPoly(mask, [np.round(poly).astype(np.int32)], 1)
    alpha[mask > 0] = 150
    rgb[mask > 0] = (255, 255, 255)
    return np.ascontiguousarray(np.dstack([rgb, alpha]))

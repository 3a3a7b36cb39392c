"""Feature displacements: where each line's points sit in `FaceFeatures.all_points()`, and the
target − base displacement of every base point (what drives the FIX warp)."""
from __future__ import annotations

import numpy as np

from core.errors import ShowFaceError
from core.face.features import LINE_NAMES, POINT_NAMES, FaceFeatures


def feature_layout(features: FaceFeatures) -> dict[str, slice]:
    """Where each line's / point's coordinates sit in `features.all_points()`."""
    out, at = {}, 0
    for n in LINE_NAMES:
        if n in features.lines:
            k = len(features.lines[n].points)
            out[n] = slice(at, at + k)
            at += k
    for n in POINT_NAMES:
        if n in features.points:
            out[n] = slice(at, at + 1)
            at += 1
    return out


def displacements(base: FaceFeatures, target: FaceFeatures) -> np.ndarray:
    """target − base for every base feature point (N, 2); a line the target lacks stays put."""
    d = np.zeros((len(base.all_points()), 2))
    for name, sl in feature_layout(base).items():
        if name in base.lines:
            if name not in target.lines:
                continue
            a, b = base.lines[name].points, target.lines[name].points
            if a.shape != b.shape:
                raise ShowFaceError(
                    f"target line {name} has {len(b)} points, the base has {len(a)}",
                    hint="make target features from the base with an FTF (same points per line)")
            d[sl] = b - a
        elif name in target.points:
            d[sl] = target.points[name] - base.points[name]
    return d


def target_points(base: FaceFeatures, target: FaceFeatures) -> np.ndarray:
    """The target position of every base feature point (a line the target lacks stays put)."""
    return base.all_points() + displacements(base, target)

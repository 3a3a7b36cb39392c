"""A newly appeared area (thesis §4.5.1): the open inside of the mouth, from the inner lip lines
or estimated from the outer ones."""
from __future__ import annotations

import numpy as np

from core.face.features import FaceFeatures

# A closed-lips mouth is this tall (outer lines) per unit of mouth width; more means an opening.
CLOSED_LIPS_HEIGHT = 0.30


def _line_at(points: np.ndarray, x: np.ndarray) -> np.ndarray:
    order = np.argsort(points[:, 0])
    return np.interp(x, points[order, 0], points[order, 1])


def mouth_width(features: FaceFeatures) -> float:
    pts = [features.lines[n].points for n in ("HighLipTop", "LowLipBottom", "HighLipBottom",
                                              "LowLipTop") if n in features.lines]
    if not pts:
        return 0.0
    p = np.concatenate(pts)
    return float(p[:, 0].max() - p[:, 0].min())


def mouth_interior(features: FaceFeatures, openness: float | None = None, samples: int = 24
                   ) -> np.ndarray | None:
    """The polygon (K, 2) of the mouth's open inside, or None when the mouth is closed/unknown.

    From the inner lip lines when they exist. Otherwise estimated from the outer lines: the part
    of the outer mouth taller than closed lips are (CLOSED_LIPS_HEIGHT × width), centred between
    them. `openness` (inner height / mouth width) overrides the measured opening.
    """
    L = features.lines
    if "HighLipBottom" in L and "LowLipTop" in L and openness is None:
        top, bottom = L["HighLipBottom"].points, L["LowLipTop"].points
    elif "HighLipTop" in L and "LowLipBottom" in L:
        top, bottom = L["HighLipTop"].points, L["LowLipBottom"].points
    else:
        return None
    lo = max(top[:, 0].min(), bottom[:, 0].min())
    hi = min(top[:, 0].max(), bottom[:, 0].max())
    if hi - lo < 2:
        return None
    x = np.linspace(lo, hi, samples)
    yt, yb = _line_at(top, x), _line_at(bottom, x)
    if not ("HighLipBottom" in L and "LowLipTop" in L) or openness is not None:
        width = hi - lo
        height = yb - yt
        closed = CLOSED_LIPS_HEIGHT * width
        # the lips' profile: tallest in the middle, nothing at the corners
        profile = np.sqrt(np.clip(1 - ((x - (lo + hi) / 2) / (width / 2)) ** 2, 0, 1))
        if openness is None:
            gap = np.clip(height.max() - closed, 0, None) * profile
        else:
            gap = max(float(openness), 0.0) * width * profile
        mid = (yt + yb) / 2
        yt, yb = mid - gap / 2, mid + gap / 2
    if float(np.max(yb - yt)) < 1.0:
        return None
    return np.concatenate([np.stack([x, yt], 1), np.stack([x[::-1], yb[::-1]], 1)])

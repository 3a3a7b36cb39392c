"""A newly appeared area (thesis §4.5.1): the open inside of the mouth, from the inner lip lines
or estimated from the outer ones; and how far a photo's real opening reaches past its marked
inner lip lines (lip_rims)."""
from __future__ import annotations

import cv2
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


# --- how far an open mouth's dark inside (or teeth) reaches past the marked inner lip lines ---
# A detector's inner lip lines often sit a few pixels inside the real opening; a mouth closed
# from them then meets with the lips' dark (or toothed) inner rims. Measured once, on the photo.
_RIM_STEP = 0.5       # px between samples going from the inner line into the lip
_RIM_MAX_SHARE = 0.5  # the rim is at most this share of the lip's thickness
_RIM_DARK = 0.75      # darker than this share of the lip body's luma: not lip
_RIM_TEETH = 25.0     # brighter than the lip body by this and less colourful: teeth


def lip_rims(image: np.ndarray, upper_inner: np.ndarray, lower_inner: np.ndarray,
             upper_outer: np.ndarray, lower_outer: np.ndarray, xs: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Per x in xs, how many px from each marked inner lip line into the lip (up for the upper,
    down for the lower) the photo still shows the mouth's inside: dark or teeth, not the lip's
    colour. Lines are (N, 2) sorted by x; image RGB. Returns (upper_rim, lower_rim)."""
    rgb = np.asarray(image, np.float32)
    luma = rgb @ np.array([0.299, 0.587, 0.114], np.float32)
    chroma = (rgb.max(2) - rgb.min(2)) / np.maximum(luma, 1.0)
    out = []
    for inner, outer, sign in ((upper_inner, upper_outer, -1.0), (lower_inner, lower_outer, 1.0)):
        yi, yo = np.interp(xs, *inner.T), np.interp(xs, *outer.T)
        thick = np.abs(yo - yi)
        steps = np.arange(0, int(np.ceil(_RIM_MAX_SHARE * thick.max() / _RIM_STEP)) + 1) * _RIM_STEP
        ys = (yi[None] + sign * steps[:, None]).astype(np.float32)
        X = np.broadcast_to(xs, ys.shape).astype(np.float32)
        L = cv2.remap(luma, X, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        C = cv2.remap(chroma, X, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        # the lip's body: its middle third, all columns (robust to a rim in some of them)
        mid = np.linspace(0.35, 0.65, 5)[:, None] * (yo - yi)[None] + yi[None]
        Xm = np.broadcast_to(xs, mid.shape).astype(np.float32)
        body_l = float(np.median(cv2.remap(luma, Xm, mid.astype(np.float32), cv2.INTER_LINEAR)))
        body_c = float(np.median(cv2.remap(chroma, Xm, mid.astype(np.float32), cv2.INTER_LINEAR)))
        inside = (L < _RIM_DARK * body_l) | ((L > body_l + _RIM_TEETH) & (C < 0.7 * body_c))
        inside &= steps[:, None] <= _RIM_MAX_SHARE * thick[None]
        # the rim ends at the first lip-coloured sample going outward
        first_lip = np.argmax(~inside, axis=0)
        first_lip = np.where((~inside).any(0), first_lip, len(steps) - 1)
        out.append(steps[first_lip])
    return out[0], out[1]

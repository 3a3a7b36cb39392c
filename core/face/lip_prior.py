"""What one model person's expression can say about another person's lips.

An expression FTF learned from a single person carries three things on the lips: the corners'
motion (a smile's pull up and out, the part every smiler shares), the lips' overall shift, and
the rest: how that one mouth changed shape between the corners and how far its lips parted.
Measured on the IMM smiles (core.eval.transfer, 20 people), that rest is personal: transferred
whole it makes the lip points between the corners land *further* from another person's real
smile than not moving them at all, while the corners come twice as close. Averaging many model
people cancels it; with one model person nothing does, so `damp_lip_shape` keeps it at a
fraction. The opening is also left to the visemes that own it when the character talks and
smiles at once.

The fraction (0.5) comes from two-fold cross-validation over the IMM people: chosen on ten,
measured on the other ten, both ways, 0.25 and 0.5 score within 0.01 of each other and both
beat keeping everything on the held-out half; 0.5 keeps more of the model.
tests/core/face/test_ftf_transfer.py reruns that check.
"""
from __future__ import annotations

import numpy as np

from core.face.features import FaceFeatures

# (outer, outer) and (inner, inner) pairs whose vertical separation is the lips' opening
_LIP_PAIRS = (("HighLipTop", "LowLipBottom"), ("HighLipBottom", "LowLipTop"))
LIP_LINES = ("HighLipTop", "HighLipBottom", "LowLipTop", "LowLipBottom")
ONE_PERSON_KEEP = 0.5


def _corner_part(vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The vectors the corners' motion alone implies along a lip line: the two end vectors
    interpolated by horizontal position."""
    span = points[-1, 0] - points[0, 0]
    t = (points[:, 0] - points[0, 0]) / span if abs(span) > 1e-9 else np.zeros(len(points))
    t = np.clip(t, 0.0, 1.0)[:, None]
    return vectors[0][None] * (1 - t) + vectors[-1][None] * t


def _opening_change(mapping: FaceFeatures, source: FaceFeatures, upper: str, lower: str):
    """Per point of each line: how much the vertical gap to the other line grows (interpolated
    at the point's x on the other line)."""
    su, sl = source.lines[upper].points, source.lines[lower].points
    mu, ml = mapping.lines[upper].points, mapping.lines[lower].points
    ou, ol = np.argsort(su[:, 0]), np.argsort(sl[:, 0])
    lower_at_upper = np.interp(su[:, 0], sl[ol, 0], ml[ol, 1])
    upper_at_lower = np.interp(sl[:, 0], su[ou, 0], mu[ou, 1])
    return lower_at_upper - mu[:, 1], ml[:, 1] - upper_at_lower


def damp_lip_shape(source: FaceFeatures, mapping: FaceFeatures,
                   keep: float = ONE_PERSON_KEEP) -> FaceFeatures:
    """A copy of `mapping` (vectors at `source`'s points, face frame) whose lip vectors keep
    the corners' motion and each line's mean shift whole, and `keep` of the shape change between
    the corners and of the lips' parting (which moves the corners only vertically).
    keep = 1 returns the vectors unchanged."""
    out = mapping.copy()
    if keep >= 1.0:
        return out
    for n in LIP_LINES:
        if n not in out.lines or n not in source.lines or len(source.lines[n].points) < 3:
            continue
        m, s = out.lines[n].points, source.lines[n].points
        own = (m - _corner_part(m, s))[1:-1]  # the points between the corners, beyond them
        shift = own.mean(axis=0)
        m[1:-1] += (keep - 1.0) * (own - shift)
    for upper, lower in _LIP_PAIRS:
        if not all(n in out.lines and n in source.lines for n in (upper, lower)):
            continue
        grow_u, grow_l = _opening_change(out, source, upper, lower)
        # each lip takes back half of the parting it is not to keep
        out.lines[upper].points[:, 1] += (1 - keep) * grow_u / 2
        out.lines[lower].points[:, 1] -= (1 - keep) * grow_l / 2
    return out

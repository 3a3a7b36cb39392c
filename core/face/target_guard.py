"""Consistent warp targets: inner features first. Nearby feature points of different rank must
not cross, or no one-to-one warp can meet them; the outline gives way to the eyes, brows, nose
and lips."""
from __future__ import annotations

import numpy as np

from core.face.face_frame import face_frame
from core.face.features import FaceFeatures
from core.face.line_weights import line_segments


# Which features give way when target points would cross (0 wins). An FTF learned on other
# people moves the outline (IMM's occluding contour, the estimated crown and hair line) by much
# more than the brows and eyes next to it: under a 30° turn the near-side contour runs 40 px out
# from a brow end 5 px away, the far-side one across it. No one-to-one warp meets both; the eyes
# and brows are what a viewer looks at, so the outline gives way.
_INNER = ("Eye", "Brow", "Nose", "Lip")


# Within one lip or brow, the line that is often estimated (IMM has no inner lips or lower brow
# lines) keeps to the one that is always marked, over a short reach (a lip's thickness).
FOLLOWS = {"HighLipBottom": "HighLipTop", "LowLipTop": "LowLipBottom",
           "RightBrowBottom": "RightBrowTop", "LeftBrowBottom": "LeftBrowTop"}
FOLLOW_REACH = 0.3  # IOD units
# How far (× their base distance) a lower-ranked point may part from or slide past an inner one
STRETCH = 1.5


def feature_rank(name: str) -> int:
    if any(k in name for k in _INNER):
        return 0
    if name in ("Head", "LeftEar", "RightEar"):
        return 2
    if name == "Hair":
        return 3
    return 1  # the named (FDP) points


class TargetGuard:
    """Keeps nearby feature points of different rank (and a FOLLOWS line and its leader) from
    crossing: the lower-ranked point of each pair within `radius` (IOD units) moves so that
    the pair does not close in by more than `lipschitz` × their base distance + `slack` (the
    relative displacement towards each other), nor part or slide past each other by more than
    `stretch` × that distance + slack (projections, smoothed along its line). Only closing in
    folds a warp over; parting stretches the skin between them (a turned head's near cheek
    moving out from the eye and nose: the side that comes into view), so it is bounded more
    loosely — except from a brow (and for a FOLLOWS line), which keeps `lipschitz` both ways.
    A target that already satisfies this is left exactly as it is: features land where sent."""

    def __init__(self, features: FaceFeatures, layout: dict[str, slice], radius: float = 0.8,
                 lipschitz: float = 0.75, slack: float = 0.5, rounds: int = 10,
                 spread: int = 6, stretch: float = STRETCH):
        pts = features.all_points()
        rank = np.zeros(len(pts), int)
        for name, sl in layout.items():
            rank[sl] = feature_rank(name)
        r = radius * face_frame(features).iod
        dist = np.linalg.norm(pts[None, :, :] - pts[:, None, :], axis=-1)
        pair = (rank[:, None] < rank[None, :]) & (dist < r)
        near = dist < FOLLOW_REACH * face_frame(features).iod
        follow = np.zeros_like(pair)
        for follower, leader in FOLLOWS.items():
            if follower in layout and leader in layout:
                follow[layout[leader], layout[follower]] = near[layout[leader], layout[follower]]
        pair |= follow
        self.i, self.j = np.nonzero(pair)
        # slack (pixels): coincident points (the Chin on the Head line) may differ sub-pixel
        self.bound = lipschitz * dist[self.i, self.j] + slack  # closing in
        # parting and sliding. A brow keeps its neighbours at `lipschitz`: a brow is about one
        # grid cell thick, and the coarse grid cannot stretch the skin beside its end without
        # drawing the brow out with it; a follower keeps to its leader (a lip's thickness)
        brow = np.zeros(len(pts), bool)
        for name, sl in layout.items():
            brow[sl] = "Brow" in name
        tight = brow[self.i] | follow[self.i, self.j]
        self.loose = np.where(tight, lipschitz, stretch) * dist[self.i, self.j] + slack
        self.e = (pts[self.j] - pts[self.i]) / np.maximum(dist[self.i, self.j], 1e-9)[:, None]
        self._tight = tight
        self.rounds = rounds
        self.n = len(pts)
        # S smooths a correction along each line ([1 2 1]/4, closed lines wrap), a point's alone
        S = np.eye(self.n)
        for name, sl in layout.items():
            if name not in features.lines or sl.stop - sl.start < 3:
                continue
            k = sl.stop - sl.start
            idx = np.arange(sl.start, sl.stop)
            closed = len(line_segments(features.lines[name].points)[0]) == k
            prev = np.roll(idx, 1) if closed else np.concatenate([idx[:1], idx[:-1]])
            nxt = np.roll(idx, -1) if closed else np.concatenate([idx[1:], idx[-1:]])
            S[idx] = 0.0
            np.add.at(S, (idx, idx), 0.5)
            np.add.at(S, (idx, prev), 0.25)
            np.add.at(S, (idx, nxt), 0.25)
        # spread over a few points so the outline gives way as a whole, not with a notch
        self._smooth = np.linalg.matrix_power(S, spread)

    def _limited(self, rel: np.ndarray) -> np.ndarray:
        """The pairs' relative displacements (j − i) within the bounds: a tight pair's within
        its ball (radius bound); a loose one's along the base direction from i to j at least
        −bound (closing in) and at most loose (parting), across it at most loose."""
        out = rel.copy()
        t, l = self._tight, ~self._tight
        if t.any():
            r = rel[t]
            out[t] = r * np.minimum(1.0, self.bound[t] / np.maximum(np.hypot(r[:, 0], r[:, 1]),
                                                                    1e-12))[:, None]
        if l.any():
            r, e = rel[l], self.e[l]
            along = r[:, 0] * e[:, 0] + r[:, 1] * e[:, 1]
            across = r - along[:, None] * e
            norm = np.hypot(across[:, 0], across[:, 1])
            loose = self.loose[l]
            along = np.clip(along, -self.bound[l], loose)
            out[l] = along[:, None] * e + across * np.minimum(1.0, loose / np.maximum(norm, 1e-12))[:, None]
        return out

    def __call__(self, d: np.ndarray) -> np.ndarray:
        """Displacements d (N, 2) of the base points, made consistent."""
        if len(self.i) == 0:
            return d
        d = np.array(d, dtype=np.float64)
        b, L, e = self.bound + 1e-6, self.loose + 1e-6, self.e
        for k in range(self.rounds + 2):
            rel = d[self.j] - d[self.i]
            along = rel[:, 0] * e[:, 0] + rel[:, 1] * e[:, 1]
            n2 = rel[:, 0] ** 2 + rel[:, 1] ** 2
            bad = np.where(self._tight, n2 > b * b,
                           (along < -b) | (along > L) | (n2 - along ** 2 > L * L))
            if not bad.any():
                break
            # the point j's displacement pulled into the bounds around d_i
            j = self.j[bad]
            delta = self._limited(rel)[bad] - rel[bad]
            count = np.maximum(np.bincount(j, minlength=self.n), 1)
            step = np.stack([np.bincount(j, delta[:, 0], self.n),
                             np.bincount(j, delta[:, 1], self.n)], 1) / count[:, None]
            d = d + (self._smooth @ step if k < self.rounds else step)
        return d

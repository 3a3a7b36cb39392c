"""A character's face in output pixels: face state -> target features -> warped photo.

This is the render side's one door to core.face:
* target features: the character's FTF library (core.face.ftf). Each FTF's displacement on the
  base (eq. 4.10's normalized M) is computed once, so a frame's talking + expression mix
  (eq. 4.11) is a weighted sum; a head turn on top of a mix is calibrated to it (eq. 4.12,
  core.face.ftf.apply_mix) to first order: once per (turn, state) pair, weighted per frame. States the library lacks (and blinks, roll) fall
  back to MPEG-4 FAP semantics (core.render.fap_semantics).
* the warp: core.face.warp.FixWarper, built on the face's region of interest only (the face
  plus a margin; the FIX field is zero at its border, so the rest of the frame is the photo).
* newly visible areas: core.face.newareas fills an opened mouth (when the photo's is closed);
  where a turn stretches the photo, a character's second (profile) photo warped to the same
  target is used instead.
"""
from __future__ import annotations

import cv2
import numpy as np

from core.face import ftf as ftf_module
from core.face.features import FaceFeatures
from core.face.newareas import fill_mouth
from core.face.warp import FixWarper
from core.fml.state import FaceState
from core.render import fap_semantics
from core.render.generators.base import i420_planes, to_i420

HEAD_KEYS = {"yaw": ("head:yaw+30", "head:yaw-30", 30.0),
             "pitch": ("head:pitch+20", "head:pitch-20", 20.0)}


def face_roi(features: FaceFeatures, width: int, height: int, margin: float = 0.6):
    """(x0, y0, x1, y1): the features' box grown by `margin` of its size on every side."""
    pts = features.all_points()
    lo, hi = pts.min(0), pts.max(0)
    pad = margin * (hi - lo)
    x0, y0 = np.floor(np.maximum(lo - pad, 0)).astype(int)
    x1, y1 = np.ceil(np.minimum(hi + pad, [width, height])).astype(int)
    return int(x0), int(y0), int(x1), int(y1)


class FaceModel:
    def __init__(self, character, image: np.ndarray, features: FaceFeatures, library=None):
        self.character = character
        self.image = image
        self.features = features
        self.frame = fap_semantics.FaceFrame(features)
        self.in_mouth = character.in_mouth_image
        self._ftf = ftf_module
        self.library = library if library is not None else _load_library(character, features)
        self._disp = {key: _flat(ftf_module.displacement(ftf, features), features)
                      for key, ftf in self.library.items()}
        self._semantic: dict[str, np.ndarray] = {}
        self._calib: dict[tuple[str, str], np.ndarray] = {}
        h, w = image.shape[:2]
        self.roi = face_roi(features, w, h)
        x0, y0, x1, y1 = self.roi
        crop = np.ascontiguousarray(image[y0:y1, x0:x1])
        local = features.transformed(lambda p: p - np.array([x0, y0]))
        self._base_points = features.all_points()
        step = max(4, int(round(0.12 * self.frame.es)))  # a few cells across an eye
        self._warper = FixWarper(crop, local, grid_step=step, mouth_image=self.in_mouth)
        self._even_roi = (x0 // 2 * 2, y0 // 2 * 2, min(w, -(-x1 // 2) * 2), min(h, -(-y1 // 2) * 2))
        self._base_yuv = to_i420(image)
        self._second = self._second_photo(character, w, h, step)
        # one notion of "the base's lips are apart": core.face.newareas.mouth_split's. Then the
        # warp shows the photo's own mouth (teeth with the upper lip, a newly opened band from
        # the in-mouth image) and the lips close at rest while talking; else fill_mouth paints
        # an opened mouth here
        self._fill = self._warper.mouth is None
        self._closable = not self._fill and mouth_opening(features) > 0

    def _second_photo(self, character, w: int, h: int, step: int):
        """A warper of the character's second (profile) photo on the same region, or None: it
        shows what a turned head uncovers (thesis §4.5.3, core.face.newareas)."""
        if character.profile_image is None or character.profile_features is None:
            return None
        ph, pw = character.profile_image.shape[:2]
        img = cv2.resize(character.profile_image, (w, h), interpolation=cv2.INTER_AREA)
        x0, y0, x1, y1 = self.roi
        feats = character.profile_features.transformed(
            lambda p: p * np.array([w / pw, h / ph]) - np.array([x0, y0]))
        return FixWarper(np.ascontiguousarray(img[y0:y1, x0:x1]), feats, grid_step=step)

    # ---- target features --------------------------------------------------------------------
    def _delta(self, key: str, kind: str, name: str) -> np.ndarray:
        """Displacement of one state at full amount: from the library, else by FAP semantics."""
        if key in self._disp:
            return self._disp[key]
        if key not in self._semantic:
            vis = {name: 1.0} if kind == "viseme" else {}
            expr = {name: 1.0} if kind == "expr" else {}
            tgt = fap_semantics.target_features(self.features, self.frame, vis, expr, {}, {})
            self._semantic[key] = tgt.all_points() - self._base_points
        return self._semantic[key]

    def _closing(self, viseme: str) -> float:
        """How far viseme `viseme` closes an open base mouth, 0..1, by what the lips do in it
        (LIP_CLOSING); the open visemes open from the photo's own opening. Closing for every
        viseme (the plain sum of weights) made the demo talk with a mouth narrower than its
        smile at rest (its library opens A 2.6 px, the photo 7); closing by how little a viseme
        opened on its models also closed the lips on n, t, d and s, which lips do not do."""
        return LIP_CLOSING.get(viseme, 0.0) if self._closable else 0.0

    def _calibration(self, head: str, term: str) -> np.ndarray:
        """How the head turn's displacement changes when `term` is applied at full amount:
        core.face.ftf's perspective calibration (eq. 4.12) of the turn to that one state, minus
        the plain turn. A frame's turn is the plain one plus the amount-weighted sum of these,
        so the (costly) calibration runs once per pair instead of once per frame."""
        key = (head, term)
        if key not in self._calib:
            # core.face.ftf.apply_mix(base, [(term, 1)], (head, 1)) minus base, term and head,
            # with the term's displacement on the base taken from _disp instead of redone
            lib = self.library
            turn = self._ftf.calibrate(lib[head], [(lib[term], 1.0)])
            mixed = _unflat(self._base_points + self._disp[term], self.features)
            self._calib[key] = (_flat(self._ftf.displacement(turn, mixed), self.features)
                                - self._disp[head])
        return self._calib[key]

    def target(self, state: FaceState) -> FaceFeatures:
        terms = [(f"viseme:{v}", "viseme", v, w) for v, w in state.visemes.items()
                 if v != "NULL" and w]
        terms += [(f"expr:{e}", "expr", e, a) for e, a in state.expressions.items() if a]
        semantic = np.zeros_like(self._base_points)
        lib_terms = []
        for key, kind, name, amount in terms:
            if key in self._disp:
                lib_terms.append((key, amount))
            else:
                semantic += amount * self._delta(key, kind, name)
        # the visemes were learned from closed-mouth neutral faces: on a photo whose lips are
        # apart, the closed ones (m/p/b) close them (see _closing); at rest it is the photo
        talk = sum(w * self._closing(v) for v, w in state.visemes.items() if v != "NULL" and w > 0)
        pts = self._base_points + semantic
        for key, amount in lib_terms:
            pts = pts + amount * self._disp[key]
        head_left = dict(state.head)
        for axis, (pos, neg, deg) in HEAD_KEYS.items():
            angle = head_left.get(axis, 0.0)
            key = pos if angle > 0 else neg
            if not angle or key not in self._disp:
                continue
            turn = self._disp[key].copy()
            for k, a in lib_terms:  # eq. 4.12, to first order in the mix (see _calibration)
                turn += a * self._calibration(key, k)
            pts = pts + (abs(angle) / deg) * turn
            head_left.pop(axis)
        out = _unflat(pts, self.features)
        if talk > 0:
            # closed at last: whatever gap the mix leaves (the m FTF's own, a smile's) is shut
            # by the closing share, so a sealed m is 0 px; lips that crossed meet instead
            out = close_lips(out, _sealed(talk))
            _keep_apart(out, 0.0)
        rest = {k: v for k, v in head_left.items() if v}
        if rest or state.faps:
            out = fap_semantics.target_features(out, self.frame, {}, {}, rest, state.faps)
        return out

    # ---- the frame ----------------------------------------------------------------------
    def _patch(self, target: FaceFeatures) -> np.ndarray:
        """The warped region of interest (the rest of the frame is the photo)."""
        x0, y0, x1, y1 = self.roi
        local = target.transformed(lambda p: p - np.array([x0, y0]))
        if self._second is None:
            return self._warper.warp(local)
        # where the base photo is stretched, the second photo warped alike; then, as warp()
        # does, the newly appeared band of a mouth the photo shows open (fill=False: a closed
        # base's mouth is filled on the whole frame by render)
        return self._warper.render(local, fill=not self._fill, enhance=self._second)

    def _fills(self, target: FaceFeatures) -> bool:
        return self._fill and mouth_opening(target) >= 1.0

    def render(self, target: FaceFeatures) -> np.ndarray:
        x0, y0, x1, y1 = self.roi
        out = self.image.copy()
        out[y0:y1, x0:x1] = self._patch(target)
        if not self._fills(target):
            return out
        # the in-mouth image: the character's own, or core.face's generic one
        return fill_mouth(out, target, self.in_mouth)

    def render_yuv(self, target: FaceFeatures) -> np.ndarray:
        """`render(target)` as I420 (core.render.generators.base.to_i420), without making the
        RGB frame: the photo's I420 with only the region of interest converted. 4:2:0 takes
        each 2x2 block on its own, so the region, grown to even bounds, converts alike."""
        if self._fills(target):  # the mouth fill paints the whole frame: convert all of it
            return to_i420(self.render(target))
        x0, y0, x1, y1 = self.roi
        ex0, ey0, ex1, ey1 = self._even_roi
        region = self.image[ey0:ey1, ex0:ex1].copy()
        region[y0 - ey0:y1 - ey0, x0 - ex0:x1 - ex0] = self._patch(target)
        out = self._base_yuv.copy()
        for dst, src, s in zip(i420_planes(out), i420_planes(to_i420(region)), (1, 2, 2)):
            dst[ey0 // s:ey1 // s, ex0 // s:ex1 // s] = src
        return out


def _flat(f: FaceFeatures, like: FaceFeatures) -> np.ndarray:
    """Points of `f` in `like`'s order (FaceFeatures.all_points); missing ones are zero."""
    parts_ = []
    from core.face.features import LINE_NAMES, POINT_NAMES
    for n in LINE_NAMES:
        if n in like.lines:
            parts_.append(f.lines[n].points if n in f.lines else np.zeros_like(like.lines[n].points))
    for n in POINT_NAMES:
        if n in like.points:
            parts_.append((f.points[n] if n in f.points else np.zeros(2))[None])
    return np.concatenate(parts_)


def _unflat(pts: np.ndarray, like: FaceFeatures) -> FaceFeatures:
    from core.face.features import LINE_NAMES, POINT_NAMES
    out = like.copy()
    i = 0
    for n in LINE_NAMES:
        if n in out.lines:
            k = len(out.lines[n].points)
            out.lines[n].points = pts[i:i + k].copy()
            i += k
    for n in POINT_NAMES:
        if n in out.points:
            out.points[n] = pts[i].copy()
            i += 1
    return out


def _load_library(character, features) -> dict:
    from core.character.ftf_library import load_library
    return load_library(character)


# Visemes (thesis Table 4-1) that bring the lips together: m (p, b, m) presses them; v (f, v)
# puts the lower lip to the upper teeth.
LIP_CLOSING = {"m": 1.0, "v": 1.0}
# the closing share from which the lips are sealed: the viseme track fades each run over up to
# two frames, so a short m never reaches weight 1 (0.83 of a two-frame run at 25 fps, 0.71 of a
# one-frame b between vowels) though the lips stay shut for the whole stop; a neighbour's
# share (a fade, at most a half) only partly closes them (_sealed)
LIP_SEAL = 2 / 3


def _sealed(share: float) -> float:
    """How far the lips close (0..1) for a frame's closing share: as the share up to a third (a
    neighbour's fade), then steeper to shut at LIP_SEAL."""
    knee = 1 / 3
    if share <= knee:
        return share
    return min(1.0, knee + (share - knee) * (1 - knee) / (LIP_SEAL - knee))


CHIN_FOLLOWS = 0.5  # of the lower lip's middle motion: closing lips raise the jaw only partly


def close_lips(features: FaceFeatures, amount: float = 1.0) -> FaceFeatures:
    """The face with its lips closed: the inner lip lines (HighLipBottom, LowLipTop) meet at
    their common midline, each point moving half the gap at its x (none where they touch);
    the lower outer lip (LowLipBottom) follows the lower inner lip's motion, the chin part of it.
    amount (0..1): that share of the way (1: touching)."""
    out = features.copy()
    top, bottom = out.lines.get("HighLipBottom"), out.lines.get("LowLipTop")
    if top is None or bottom is None:
        return out
    tx, ty = fap_semantics._sorted_xy(top.points.copy())
    bx, by = fap_semantics._sorted_xy(bottom.points.copy())
    gap_top = np.maximum(np.interp(top.points[:, 0], bx, by) - top.points[:, 1], 0.0)
    gap_bottom = np.maximum(bottom.points[:, 1] - np.interp(bottom.points[:, 0], tx, ty), 0.0)
    top.points[:, 1] += amount * gap_top / 2
    bottom.points[:, 1] -= amount * gap_bottom / 2
    # the lower lip's motion by x
    ox, oy = bx, -amount * np.maximum(by - np.interp(bx, tx, ty), 0.0) / 2
    low = out.lines.get("LowLipBottom")
    if low is not None:  # zero beyond the inner lip's ends (the corners)
        low.points[:, 1] += np.interp(low.points[:, 0], ox, oy, left=0.0, right=0.0)
    if "Chin" in out.points:
        out.points["Chin"][1] += CHIN_FOLLOWS * float(oy.min(initial=0.0))
    return out


def _keep_apart(f: FaceFeatures, least: float) -> None:
    """In place: the inner lips of `f` at least `least` px apart between the corners, each
    side moving half of what is missing (least 0: never crossed; the talking m and v mixes can
    push the lower lip past the upper one, and crossed lines are no face's)."""
    top, bottom = f.lines.get("HighLipBottom"), f.lines.get("LowLipTop")
    if top is None or bottom is None:
        return
    tx, ty = fap_semantics._sorted_xy(top.points.copy())
    bx, by = fap_semantics._sorted_xy(bottom.points.copy())
    lo, hi = max(tx[0], bx[0]), min(tx[-1], bx[-1])
    for line, (ox, oy), sign in ((top, (bx, by), -1.0), (bottom, (tx, ty), 1.0)):
        x, y = line.points[:, 0], line.points[:, 1]
        gap = sign * (y - np.interp(x, ox, oy))
        inner = (x > lo + 0.5) & (x < hi - 0.5)
        line.points[:, 1] = y + sign * np.where(inner, np.maximum(least - gap, 0.0) / 2, 0.0)


def mouth_opening(features: FaceFeatures) -> float:
    """Inner-lip gap at the middle of the mouth, in pixels (for lip-sync measurement)."""
    top, bottom = features.lines.get("HighLipBottom"), features.lines.get("LowLipTop")
    if top is None or bottom is None:
        return 0.0
    x = float(np.median(np.concatenate([top.points[:, 0], bottom.points[:, 0]])))
    t = np.interp(x, *fap_semantics._sorted_xy(top.points))
    b = np.interp(x, *fap_semantics._sorted_xy(bottom.points))
    return float(max(0.0, b - t))

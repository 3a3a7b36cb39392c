"""The thesis's objective measures (§6.1.2.1): feature distance (eq. 6.2), regional image
distance (eq. 6.1) and geometric validity checks.

Feature distance: the predicted features are first aligned to the real ones by the least-squares
similarity over the alignment lines (the head sits elsewhere in the other photo), then
d_k = mean Euclidean distance over line k's points, D = Σ w_k d_k / Σ w_k, in pixels or divided
by a unit (the inter-ocular distance). Default weights are the lines' point counts, so D is the
mean distance over all compared points.

Which lines the alignment is fitted on decides what the distance asks. Fitted on every line, it
also fits the lines being judged and absorbs part of their error (it may slide the predicted
lips onto the real ones). Fitted on EXPRESSION_STABLE_LINES (eyes, brows, nose: the features an
expression or speech hardly moves), it asks where the judged lines land relative to the rest of
the face. A head turn moves every feature, so there no line is stable and all lines are used.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from core.errors import ShowFaceError
from core.face.align import fit_similarity, interocular
from core.face.features import FaceFeatures
from core.face.segments import corresponding_points


def _pairs(pred: FaceFeatures, truth: FaceFeatures, lines) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    names = [n for n in (lines or truth.lines) if n in truth.lines and n in pred.lines]
    return {n: (corresponding_points(truth.lines[n], pred.lines[n]), truth.lines[n].points)
            for n in names}


OUTLINES = ("Head", "Hair", "LeftEar", "RightEar")
# The lines an expression or speech hardly moves: the reference for "where do the lips land".
EXPRESSION_STABLE_LINES = ("LeftEyeTop", "LeftEyeBottom", "RightEyeTop", "RightEyeBottom",
                           "LeftBrowTop", "LeftBrowBottom", "RightBrowTop", "RightBrowBottom",
                           "Nose")


def point_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest point of the polyline (its segments)."""
    p = np.asarray(points, dtype=np.float64)[:, None, :]
    a, b = line[:-1][None], line[1:][None]
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=2), 1e-12), 0, 1)
    return np.linalg.norm(a + t[..., None] * ab - p, axis=2).min(axis=1)


def densify(line: np.ndarray, per_segment: int = 8) -> np.ndarray:
    """The polyline with per_segment evenly spaced points on each of its segments."""
    t = np.linspace(0, 1, per_segment, endpoint=False)[:, None, None]
    a, b = line[:-1], line[1:]
    pts = (a[None] + t * (b - a)[None]).transpose(1, 0, 2).reshape(-1, 2)
    return np.vstack([pts, line[-1:]])


def curve_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric mean distance between two polylines as curves (sliding along a line is free):
    the mean of a's points' distances to b and b's to a, both densified."""
    da, db = densify(a), densify(b)
    return float((point_to_polyline(da, b).mean() + point_to_polyline(db, a).mean()) / 2)


def feature_distances(pred: FaceFeatures, truth: FaceFeatures, lines=None, *,
                      align_lines=None, align: bool = True, unit: float | None = None,
                      mode: str = "points") -> dict[str, float]:
    """Per-line distance (eq. 6.2's d) after aligning pred onto truth; lines default to all
    lines both have, align_lines to the same. mode "points": mean distance between
    corresponding points (eq. 4.8-4.9 correspondence); "curve": `curve_distance`, which does not
    count a point sliding along its line (a re-marked lip); "outline": curves for the outlines
    (Head, Hair, ears: silhouettes whose points are not points of the skin, so they slide when
    the head turns) and points for the inner features."""
    if mode not in ("points", "curve", "outline"):
        raise ShowFaceError(f"unknown distance mode {mode!r}; use points, curve or outline")
    compared = _pairs(pred, truth, lines)
    if not compared:
        raise ShowFaceError("the two feature sets have no line in common to compare")
    if align:
        aligned_on = _pairs(pred, truth, align_lines or lines)
        if not aligned_on:
            raise ShowFaceError("the two feature sets have no alignment line in common")
        a = np.concatenate([p for p, _ in aligned_on.values()])
        b = np.concatenate([t for _, t in aligned_on.values()])
        sim = fit_similarity(a, b)
        compared = {n: (sim.apply(p), t) for n, (p, t) in compared.items()}
    u = unit or 1.0
    if mode in ("curve", "outline"):
        as_curve = set(compared) if mode == "curve" else set(OUTLINES)
        return {n: (curve_distance(p, t) if n in as_curve else
                    float(np.linalg.norm(p - t, axis=1).mean())) / u
                for n, (p, t) in compared.items()}
    return {n: float(np.linalg.norm(p - t, axis=1).mean() / u) for n, (p, t) in compared.items()}


def feature_distance(pred: FaceFeatures, truth: FaceFeatures, lines=None, *,
                     align_lines=None, align: bool = True, unit: float | str | None = "iod",
                     weights: dict[str, float] | None = None, mode: str = "points") -> float:
    """Eq. 6.2: D = Σ w_k d(f_k,pred, f_k,truth) / Σ w_k. unit "iod" divides by the truth's
    inter-ocular distance; a number divides by that; None keeps pixels."""
    if unit == "iod":
        unit = interocular(truth)
    d = feature_distances(pred, truth, lines, align_lines=align_lines, align=align, unit=unit,
                          mode=mode)
    w = {n: (weights or {}).get(n, float(len(truth.lines[n].points))) for n in d}
    total = sum(w.values())
    return float(sum(w[n] * d[n] for n in d) / total)


# --- eq. 6.1: regional image distance ---------------------------------------------------------
REGIONS: dict[str, tuple[str, ...]] = {
    "mouth": ("HighLipTop", "LowLipBottom", "HighLipBottom", "LowLipTop"),
    "left_eye": ("LeftEyeTop", "LeftEyeBottom", "LeftBrowTop", "LeftBrowBottom"),
    "right_eye": ("RightEyeTop", "RightEyeBottom", "RightBrowTop", "RightBrowBottom"),
    "nose": ("Nose",),
    "face": ("Head",),
}
DEFAULT_WEIGHTS = {"mouth": 0.3, "left_eye": 0.2, "right_eye": 0.2, "nose": 0.1, "face": 0.2}


def region_boxes(features: FaceFeatures, shape: tuple[int, int], margin: float = 0.15
                 ) -> dict[str, tuple[int, int, int, int]]:
    """(x0, y0, x1, y1) of each region: its lines' bounding box widened by margin·IOD."""
    h, w = shape[:2]
    pad = margin * interocular(features)
    out = {}
    for name, lines in REGIONS.items():
        pts = [features.lines[n].points for n in lines if n in features.lines]
        if not pts:
            continue
        p = np.concatenate(pts)
        x0, y0 = np.floor(p.min(axis=0) - pad).astype(int)
        x1, y1 = np.ceil(p.max(axis=0) + pad).astype(int)
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        if x1 - x0 >= 7 and y1 - y0 >= 7:
            out[name] = (int(x0), int(y0), int(x1), int(y1))
    return out


def regional_distance(image_a: np.ndarray, image_b: np.ndarray, features: FaceFeatures,
                      weights: dict[str, float] | None = None) -> dict:
    """Eq. 6.1: D = Σ w_k d_k with d_k = 1 - SSIM over region k (regions from `features`, which
    place the face in both images). Returns {"D": …, "regions": {name: d_k}, "weights": …}."""
    from skimage.metrics import structural_similarity
    a, b = np.asarray(image_a), np.asarray(image_b)
    if a.shape != b.shape:
        raise ShowFaceError(f"images differ in size: {a.shape} vs {b.shape}")
    grey = (lambda im: im.astype(np.float64).mean(axis=2) if im.ndim == 3 else im.astype(np.float64))
    ga, gb = grey(a), grey(b)
    boxes = region_boxes(features, a.shape)
    d = {}
    for name, (x0, y0, x1, y1) in boxes.items():
        d[name] = 1.0 - float(structural_similarity(ga[y0:y1, x0:x1], gb[y0:y1, x0:x1],
                                                    data_range=255.0))
    w = {n: (weights or DEFAULT_WEIGHTS).get(n, 0.0) for n in d}
    total = sum(w.values()) or 1.0
    return {"D": float(sum(w[n] * d[n] for n in d) / total), "regions": d, "weights": w}


# --- geometric validity (§6.1.2.1, third way) -------------------------------------------------
@dataclass
class Validity:
    """Named checks -> (passed, measured value)."""

    checks: dict[str, tuple[bool, float]] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return all(p for p, _ in self.checks.values())

    def failed(self) -> list[str]:
        return [n for n, (p, _) in self.checks.items() if not p]


def _corners(f: FaceFeatures, side: str) -> np.ndarray | None:
    line = f.lines.get(f"{side}EyeTop") or f.lines.get(f"{side}EyeBottom")
    return None if line is None else line.points[[0, -1]]


def _tilt(a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    return float(np.degrees(np.arctan2(d[1], d[0])))


def geometric_validity(features: FaceFeatures, reference: FaceFeatures | None = None, *,
                       max_tilt_deg: float = 6.0) -> Validity:
    """Physical rules, checked in the face frame (so a tilted photo is fine; values are in
    inter-ocular units or degrees): the eye corners lie level with each other (within max_tilt_deg of the
    eye line, or of the reference's tilt when one is given: horizontal alignment survives a head
    turn); each eye's top lies above its bottom; brows above eyes, eyes above the nose's lowest
    point, that above the mouth, the mouth above the chin; the right eye left of the left eye."""
    from core.face.align import normalized
    v = Validity()
    features = normalized(features)  # upright, in inter-ocular units
    reference = normalized(reference) if reference is not None else None
    L = features.lines
    rc, lc = _corners(features, "Right"), _corners(features, "Left")
    if rc is not None and lc is not None:
        tilt = _tilt(rc[0], lc[1])  # outer corner to outer corner
        inner = _tilt(rc[1], lc[0])
        want = 0.0
        if reference is not None and _corners(reference, "Right") is not None:
            r2, l2 = _corners(reference, "Right"), _corners(reference, "Left")
            want = _tilt(r2[0], l2[1])
        v.checks["eye_corners_level"] = (abs(tilt - want) <= max_tilt_deg, tilt - want)
        v.checks["inner_outer_parallel"] = (abs(tilt - inner) <= max_tilt_deg, tilt - inner)
        v.checks["right_eye_left_of_left_eye"] = (bool(rc[:, 0].mean() < lc[:, 0].mean()),
                                                 float(lc[:, 0].mean() - rc[:, 0].mean()))
    for side in ("Left", "Right"):
        t, b = L.get(f"{side}EyeTop"), L.get(f"{side}EyeBottom")
        if t is not None and b is not None:
            gap = float(np.mean(b.points[1:-1, 1]) - np.mean(t.points[1:-1, 1])) \
                if len(t.points) > 2 and len(b.points) > 2 else 0.0
            v.checks[f"{side.lower()}_eye_open"] = (gap >= 0, gap)

    def mean_y(names):
        pts = [L[n].points for n in names if n in L]
        return float(np.concatenate(pts)[:, 1].mean()) if pts else None
    order = [("brows", mean_y(["LeftBrowTop", "RightBrowTop"])),
             ("eyes", mean_y(["LeftEyeTop", "LeftEyeBottom", "RightEyeTop", "RightEyeBottom"])),
             ("nose_bottom", float(L["Nose"].points[:, 1].max()) if "Nose" in L else None),
             ("mouth", mean_y(["HighLipTop", "LowLipBottom"])),
             ("chin", float(L["Head"].points[:, 1].max()) if "Head" in L else None)]
    order = [(n, y) for n, y in order if y is not None]
    for (n1, y1), (n2, y2) in zip(order[:-1], order[1:]):
        v.checks[f"{n1}_above_{n2}"] = (y1 < y2, y2 - y1)
    return v

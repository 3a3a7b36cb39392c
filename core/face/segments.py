"""Segments of feature lines: control points found from geometry, and the piecewise-proportional
correspondence between two versions of a line (thesis §4.3.2-4.3.3, eq. 4.8-4.9).

Control points (Table 4-2 segment counts): eyes and brows split at their vertical extreme (top
lines at the highest point, eye bottoms at the lowest); the upper lip at the two peaks of the
cupid's bow; the other lip lines at thirds of the corner-to-corner span; the nose at its leftmost,
lowest and rightmost points; a closed Head at its rightmost, lowest and leftmost points (open: a
jaw only, at the chin); the hair line at its highest point; ears are one segment.
"""
from __future__ import annotations

import numpy as np

from core.face.features import LINE_SEGMENTS, FaceFeatures, FeatureLine


def _interior_argext(values: np.ndarray, lo: int, hi: int, largest: bool) -> int:
    """Index of the extreme of values[lo:hi] (lo >= 1 keeps control points off the ends)."""
    lo, hi = max(lo, 1), min(hi, len(values) - 1)
    if hi <= lo:
        return max(1, min(len(values) - 2, (len(values) - 1) // 2))
    part = values[lo:hi]
    return lo + int(np.argmax(part) if largest else np.argmin(part))


def _even_controls(n_points: int, n_segments: int) -> list[int]:
    cuts = np.round(np.linspace(0, n_points - 1, n_segments + 1)).astype(int)
    return sorted(set(int(c) for c in cuts))


def _nearest_x(pts: np.ndarray, x: float, lo: int, hi: int) -> int:
    lo, hi = max(lo, 1), min(hi, len(pts) - 1)
    if hi <= lo:
        return lo
    return lo + int(np.argmin(np.abs(pts[lo:hi, 0] - x)))


def is_closed(pts: np.ndarray) -> bool:
    """A line whose last point repeats its first (a full Head)."""
    return len(pts) > 3 and bool(np.allclose(pts[0], pts[-1], atol=1e-6))


def control_points(name: str, points: np.ndarray) -> list[int]:
    """Control indices (first and last included) for the named line, from its geometry."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    n = len(pts)
    n_seg = LINE_SEGMENTS.get(name, 1)
    if n < 2:
        return [0]
    x, y = pts[:, 0], pts[:, 1]
    if n_seg == 1 or n < n_seg + 1:
        cuts = [0, n - 1] if n_seg == 1 or n < 3 else _even_controls(n, min(n_seg, n - 1))
    elif name.endswith(("EyeTop", "BrowTop", "BrowBottom")):
        cuts = [0, _interior_argext(y, 1, n - 1, largest=False), n - 1]
    elif name.endswith("EyeBottom"):
        cuts = [0, _interior_argext(y, 1, n - 1, largest=True), n - 1]
    elif name == "Hair":
        cuts = [0, _interior_argext(y, 1, n - 1, largest=False), n - 1]
    elif name == "HighLipTop":
        # the two peaks of the cupid's bow, one either side of the centre dip
        mid = _nearest_x(pts, (x[0] + x[-1]) / 2, 1, n - 1)
        a = _interior_argext(y, 1, mid, largest=False)
        b = _interior_argext(y, mid + 1, n - 1, largest=False)
        cuts = [0, a, b, n - 1] if 0 < a < b < n - 1 else _even_controls(n, 3)
    elif name in ("HighLipBottom", "LowLipTop", "LowLipBottom"):
        span = x[-1] - x[0]
        a = _nearest_x(pts, x[0] + span / 3, 1, n - 1)
        b = _nearest_x(pts, x[0] + 2 * span / 3, a + 1, n - 1)
        cuts = [0, a, b, n - 1] if 0 < a < b < n - 1 else _even_controls(n, 3)
    elif name == "Nose":
        lo = _interior_argext(y, 1, n - 1, largest=True)
        a = _interior_argext(x, 1, lo, largest=False)
        b = _interior_argext(x, lo + 1, n - 1, largest=True)
        cuts = [0, a, lo, b, n - 1] if 0 < a < lo < b < n - 1 else _even_controls(n, 4)
    elif name == "Head":
        if is_closed(pts):  # clockwise from the top: image right, bottom, image left
            bottom = _interior_argext(y, 1, n - 1, largest=True)
            right = _interior_argext(x, 1, bottom, largest=True)
            left = _interior_argext(x, bottom + 1, n - 1, largest=False)
            cuts = [0, right, bottom, left, n - 1]
            if not 0 < right < bottom < left < n - 1:
                cuts = _even_controls(n, 4)
        else:  # only the jaw: two segments meeting at the chin
            cuts = [0, _interior_argext(y, 1, n - 1, largest=True), n - 1]
    else:
        cuts = _even_controls(n, n_seg)
    return sorted(set(int(c) for c in cuts))


def with_controls(features: FaceFeatures) -> FaceFeatures:
    """A copy with every line's control points recomputed from its geometry."""
    out = features.copy()
    for name, line in out.lines.items():
        line.control = control_points(name, line.points)
    return out


# --- piecewise-proportional correspondence (eq. 4.8-4.9) -------------------------------------
def _controls(line: FeatureLine) -> list[int]:
    return line.control if len(line.control) >= 2 else [0, len(line.points) - 1]


def corresponding_positions(src: FeatureLine, dst: FeatureLine) -> np.ndarray:
    """For each point of `src`, its fractional index on `dst` (eq. 4.8-4.9).

    Inside segment k a point at offset i_k corresponds to j_k = N_kd / N_ks * i_k, counted from
    the start of dst's segment k. Fractions are kept (the point between two dst points is
    interpolated) rather than rounded. Lines with different segment counts fall back to the
    whole-line proportional rule (eq. 4.7).
    """
    cs, cd = _controls(src), _controls(dst)
    n_s = len(src.points)
    if len(cs) != len(cd):
        cs, cd = [0, n_s - 1], [0, len(dst.points) - 1]
    pos = np.empty(n_s)
    idx = np.arange(n_s, dtype=np.float64)
    for k in range(len(cs) - 1):
        a, b = cs[k], cs[k + 1]
        da, db = cd[k], cd[k + 1]
        sel = slice(a, b + 1)
        length = max(b - a, 1)
        pos[sel] = da + (idx[sel] - a) * (db - da) / length
    pos[: cs[0]] = cd[0]
    pos[cs[-1]:] = cd[-1]
    return pos


def sample_at(values: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """values (N, D) linearly interpolated at fractional indices."""
    values = np.asarray(values, dtype=np.float64)
    n = len(values)
    p = np.clip(positions, 0, n - 1)
    i0 = np.floor(p).astype(int)
    i1 = np.minimum(i0 + 1, n - 1)
    w = (p - i0)[:, None]
    return values[i0] * (1 - w) + values[i1] * w


def corresponding_points(src: FeatureLine, dst: FeatureLine) -> np.ndarray:
    """The points of dst that correspond to each point of src, shape like src.points."""
    return sample_at(dst.points, corresponding_positions(src, dst))


# --- estimates of lines a source does not give (IMM, the 68-point detector) -----------------
# Proportions in inter-ocular units (IOD, eye centre to eye centre) or mouth widths; rough
# anthropometric averages, good enough for a first guess the user corrects in the studio.
UPPER_LIP_SHARE = 0.45       # closed mouth: the lips meet 45% of the way down the outer lips
UPPER_LIP_MAX = 0.13         # red of the upper lip at most 0.13 mouth widths thick
LOWER_LIP_MAX = 0.16         # and of the lower lip 0.16: beyond that the mouth is open
BROW_THICKNESS = 0.10        # IOD, at the brow's middle, tapering to its ends


def resample_by_x(pts: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """y of a left-to-right line at the given xs (x clipped to the line's span)."""
    order = np.argsort(pts[:, 0])
    px, py = pts[order, 0], pts[order, 1]
    xs = np.clip(xs, px[0], px[-1])
    return np.column_stack([xs, np.interp(xs, px, py)])


def estimate_inner_lips(top: np.ndarray, bottom: np.ndarray,
                        n: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """HighLipBottom and LowLipTop from the outer lip lines (both image left to right).

    At each x between the corners the lips' meeting line lies UPPER_LIP_SHARE of the way from
    the outer top to the outer bottom; where the outer lips are further apart than two lip
    thicknesses allow, the mouth is taken as open and the inner lines part, each lip keeping its
    largest thickness. The corners are shared with the outer lines.
    """
    left = (top[0] + bottom[0]) / 2
    right = (top[-1] + bottom[-1]) / 2
    width = float(np.linalg.norm(right - left)) or 1.0
    xs = np.linspace(left[0], right[0], n)
    yt = resample_by_x(top, xs)[:, 1]
    yb = resample_by_x(bottom, xs)[:, 1]
    h = np.maximum(yb - yt, 0.0)
    upper = np.minimum(UPPER_LIP_SHARE * h, UPPER_LIP_MAX * width)
    lower = np.minimum((1 - UPPER_LIP_SHARE) * h, LOWER_LIP_MAX * width)
    hi_bottom = np.column_stack([xs, yt + upper])
    lo_top = np.column_stack([xs, yb - lower])
    for line in (hi_bottom, lo_top):
        line[0], line[-1] = left, right
    return hi_bottom, lo_top


def estimate_brow_bottom(top: np.ndarray, iod: float) -> np.ndarray:
    """The brow's lower edge: its top line moved down by a thickness tapering to the ends."""
    seg = np.linalg.norm(np.diff(top, axis=0), axis=1)
    t = np.concatenate([[0.0], np.cumsum(seg)]) / max(seg.sum(), 1e-9)
    out = top.copy()
    out[:, 1] += BROW_THICKNESS * iod * np.sin(np.pi * t)
    return out


# The head above the jaw (face frame, IOD units): widest at the brows' height, TEMPLE_WIDTH times
# as wide there as between the jaw's ends. IMM's jaw ends at the ear lobes (0.74 IOD below the
# eye line, 1.02 IOD out, medians of the 20 neutral photos); the head's silhouette at the brows
# (above the ears, short hair included) is 1.17 times that wide (median; quartiles 1.08-1.29).
TEMPLE_WIDTH = 1.15
TEMPLE_LEVEL = -0.3
JAW_END_LEVEL = 0.74  # where IMM's jaw ends; a jaw ending higher widens less (dlib's: the eyes)
LOWER_SHARE = 0.3  # of each side's points: those between the widest point and the jaw's end


def _head_side(cx: float, end: np.ndarray, crown_v: float, n: int) -> np.ndarray:
    """n points (face frame) from the crown down one side of the head to the jaw's end: a
    quarter ellipse to the widest point at TEMPLE_LEVEL, then in to the jaw's end (vertical at
    both, a smoothstep in between). A jaw that ends nearer the brows widens less (a 68-point
    detector's reaches the eyes, about the head's width); one that ends above them is the
    widest point itself."""
    ue, ve = float(end[0]), float(end[1])
    half, sign = abs(ue - cx), (1.0 if ue >= cx else -1.0)
    if ve > TEMPLE_LEVEL:
        below = np.clip((ve - TEMPLE_LEVEL) / (JAW_END_LEVEL - TEMPLE_LEVEL), 0.0, 1.0)
        vw, wide = TEMPLE_LEVEL, (1 + (TEMPLE_WIDTH - 1) * below) * half
        n_low = max(int(round((n - 1) * LOWER_SHARE)), 1)
    else:
        vw, wide, n_low = ve, half, 0
    th = np.linspace(-np.pi / 2, 0.0, n - n_low)
    upper = np.column_stack([cx + sign * wide * np.cos(th), vw + (vw - crown_v) * np.sin(th)])
    t = np.linspace(0.0, 1.0, n_low + 1)[1:]
    h = t * t * (3 - 2 * t)
    lower = np.column_stack([cx + sign * (wide + (half - wide) * h), vw + t * (ve - vw)])
    return np.vstack([upper, lower])


def estimate_head_top(jaw: np.ndarray, features: FaceFeatures, n: int = 13) -> np.ndarray:
    """A closed Head: the jaw (image right end -> chin -> image left end) closed over the top.

    In the face frame each side rises from the jaw's end to the head's widest point at the
    brows (TEMPLE_WIDTH), then curves over to a crown as far above the eye line as the chin lies
    below it (the eyes sit about half way down the head). Returned clockwise from the crown,
    with the crown repeated at the end; each side has n - 1 points of its own.
    """
    from core.face.align import face_frame
    to_frame = face_frame(features)
    to_img = to_frame.inverse().apply
    j = to_frame.apply(jaw)
    chin_y = j[:, 1].max()
    end_r, end_l = j[0], j[-1]  # image right end, image left end
    cx = (end_r[0] + end_l[0]) / 2
    crown_y = -chin_y
    right_side = to_img(_head_side(cx, end_r, crown_y, n))[:-1]
    left_side = to_img(_head_side(cx, end_l, crown_y, n))[::-1][1:]
    pts = np.vstack([right_side, jaw, left_side])
    pts[-1] = pts[0]
    return pts


def head_controls(n_top_right: int, jaw: np.ndarray, n_total: int) -> list[int]:
    """Controls of a Head built by estimate_head_top: crown, the jaw's two ends and its chin
    (by construction, so every estimated Head splits at the same landmarks)."""
    chin = n_top_right + int(np.argmax(jaw[:, 1]))
    return [0, n_top_right, chin, n_top_right + len(jaw) - 1, n_total - 1]


def estimate_hair(features: FaceFeatures, n: int = 9) -> np.ndarray | None:
    """The hair line: an arc above the brows, one brow-to-nose-base height above them (the
    face's thirds), spanning an IOD either side of the eye midpoint."""
    from core.face.align import face_frame
    if "Nose" not in features.lines:
        return None
    to_frame = face_frame(features)
    brows = [to_frame.apply(features.lines[n_].points) for n_ in ("RightBrowTop", "LeftBrowTop")
             if n_ in features.lines]
    if not brows:
        return None
    brow_y = float(np.concatenate(brows)[:, 1].min())
    nose_y = float(to_frame.apply(features.lines["Nose"].points)[:, 1].max())
    top = brow_y - (nose_y - brow_y)
    half, drop = 1.0, 0.3  # the arc's half width and how far its ends sit below its top
    th = np.linspace(-np.pi, 0.0, n)
    pts = np.column_stack([half * np.cos(th), top + drop * (1 - np.abs(np.sin(th)))])
    return to_frame.inverse().apply(pts)


def estimate_points(features: FaceFeatures) -> dict[str, np.ndarray]:
    """FDP points from the lines: Chin (2.10) the Head's lowest point; cheeks (5.1, 5.2) a
    sixth of an IOD outside each eye centre at the nose wings' height; foreheads (11.2, 11.3)
    above each eye centre, half way from the brows to the hair line (or 0.6 IOD above)."""
    from core.face.align import eye_centres, face_frame
    to_frame = face_frame(features)
    to_img = to_frame.inverse().apply
    out: dict[str, np.ndarray] = {}
    if "Head" in features.lines:
        head = features.lines["Head"].points
        out["Chin"] = head[int(np.argmax(to_frame.apply(head)[:, 1]))].copy()
    r, l = (to_frame.apply(c[None])[0] for c in eye_centres(features))
    if "Nose" in features.lines:
        ny = float(np.median(to_frame.apply(features.lines["Nose"].points)[:, 1]))
        out["RightCheek"] = to_img(np.array([[r[0] - 1 / 6, ny]]))[0]
        out["LeftCheek"] = to_img(np.array([[l[0] + 1 / 6, ny]]))[0]
    brows = [to_frame.apply(features.lines[n_].points) for n_ in ("RightBrowTop", "LeftBrowTop")
             if n_ in features.lines]
    if brows:
        brow_y = float(np.concatenate(brows)[:, 1].min())
        fy = brow_y - 0.6
        if "Hair" in features.lines:
            fy = (brow_y + float(to_frame.apply(features.lines["Hair"].points)[:, 1].max())) / 2
        out["RightForehead"] = to_img(np.array([[r[0], fy]]))[0]
        out["LeftForehead"] = to_img(np.array([[l[0], fy]]))[0]
    return out


def complete(features: FaceFeatures, head: bool = True, hair: bool = True) -> FaceFeatures:
    """A copy with the lines a source could not give estimated (inner lips, brow bottoms, the
    top of the Head, the hair line) and the FDP points added; lines already there are kept
    with their control points, new lines get theirs from their geometry."""
    before = set(features.lines)
    from core.face.align import interocular
    out = features.copy()
    L = out.lines
    iod = interocular(out)
    if "HighLipTop" in L and "LowLipBottom" in L and not ({"HighLipBottom", "LowLipTop"} & L.keys()):
        hb, lt = estimate_inner_lips(L["HighLipTop"].points, L["LowLipBottom"].points)
        L["HighLipBottom"], L["LowLipTop"] = FeatureLine(hb), FeatureLine(lt)
    for side in ("Left", "Right"):
        if f"{side}BrowTop" in L and f"{side}BrowBottom" not in L:
            L[f"{side}BrowBottom"] = FeatureLine(estimate_brow_bottom(L[f"{side}BrowTop"].points, iod))
    if head and "Head" in L and not is_closed(L["Head"].points):
        jaw = L["Head"].points
        pts = estimate_head_top(jaw, out)
        n_top = (len(pts) - len(jaw)) // 2  # the arcs each side are equally long
        L["Head"] = FeatureLine(pts, head_controls(n_top, jaw, len(pts)))
        before.discard("Head")
    if hair and "Hair" not in L:
        h = estimate_hair(out)
        if h is not None:
            L["Hair"] = FeatureLine(h)
    for k, p in estimate_points(out).items():
        out.points.setdefault(k, p)
    for name, line in L.items():
        if name not in before and not (name == "Head" and line.control):
            line.control = control_points(name, line.points)
    return out

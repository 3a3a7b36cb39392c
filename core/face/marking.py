"""Marking help (thesis §4.3.2): turn a user's rough polyline into a feature line, refine it to the
photo, mirror a side, and the hit-testing an editor needs. Pure functions of arrays / features.

* `resample` spaces points evenly along the line; `lowpass` smooths it with a Gaussian along the
  line (the thesis's low-pass filter), keeping an open line's ends where the user put them.
* `refine` moves the line onto image edges with an active contour
  (`skimage.segmentation.active_contour`), then pulls back every point whose move would cross a
  neighbouring feature line, so an eye's top never jumps onto the brow.
* `mirror_line` copies a left feature to the right (or back) about the face's vertical axis.
"""
from __future__ import annotations

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine
from core.face.segments import control_points, is_closed


def _arclength(points: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def resample(points: np.ndarray, n: int | None = None, spacing: float | None = None) -> np.ndarray:
    """The polyline with n points (or one every `spacing` pixels) evenly along its length.
    Its ends stay; a closed line (last point = first) stays closed."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2:
        raise ShowFaceError("a feature line needs at least two points")
    s = _arclength(pts)
    if s[-1] <= 0:
        raise ShowFaceError("the line's points all lie on one spot")
    if n is None:
        n = max(2, int(round(s[-1] / (spacing or 4.0))) + 1)
    t = np.linspace(0.0, s[-1], int(n))
    # duplicate points give zero-length steps; np.interp needs increasing s
    keep = np.concatenate([[True], np.diff(s) > 0])
    return np.column_stack([np.interp(t, s[keep], pts[keep, 0]), np.interp(t, s[keep], pts[keep, 1])])


def lowpass(points: np.ndarray, sigma: float = 1.5, closed: bool | None = None) -> np.ndarray:
    """Gaussian low-pass along the line, sigma in points. Open lines keep their two ends
    (the filter is applied to the line's offset from its end-to-end chord, so ends pin it)."""
    from scipy.ndimage import gaussian_filter1d
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if sigma <= 0 or len(pts) < 3:
        return pts.copy()
    closed = is_closed(pts) if closed is None else closed
    if closed:
        body = gaussian_filter1d(pts[:-1], sigma, axis=0, mode="wrap")
        return np.vstack([body, body[:1]])
    t = np.linspace(0, 1, len(pts))[:, None]
    chord = pts[0] * (1 - t) + pts[-1] * t
    off = gaussian_filter1d(pts - chord, sigma, axis=0, mode="constant", cval=0.0)
    out = chord + off
    out[0], out[-1] = pts[0], pts[-1]
    return out


def smooth_line(name: str, line: FeatureLine, spacing: float = 4.0, sigma: float = 1.5) -> FeatureLine:
    """A user's rough line as a feature line: resampled every `spacing` px, low-pass filtered,
    control points recomputed from the geometry (Table 4-2)."""
    pts = lowpass(resample(line.points, spacing=spacing), sigma)
    return FeatureLine(pts, control_points(name, pts))


# --- active contour refinement ----------------------------------------------------------------
def _segments_cross(p0, p1, q0, q1) -> np.ndarray:
    """For moves p0->p1 (N,2) and segments q0->q1 (M,2): the fraction t in [0, 1] of each move at
    which it first crosses any segment (1 where none)."""
    d = p1 - p0
    e = q1 - q0
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    w = q0[None] - p0[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]) / denom
        u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / denom
    hit = (np.abs(denom) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return np.where(hit, t, 1.0).min(axis=1) if len(e) else np.ones(len(p0))


def polylines_cross(a: np.ndarray, b: np.ndarray, ignore_near: np.ndarray | None = None,
                    tol: float = 1.0) -> bool:
    """Whether polyline a crosses polyline b (crossings within tol of `ignore_near` points,
    e.g. shared eye corners, do not count)."""
    a0, a1, b0, b1 = a[:-1], a[1:], b[:-1], b[1:]
    d, e = a1 - a0, b1 - b0
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    w = b0[None] - a0[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]) / denom
        u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / denom
    hit = (np.abs(denom) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    if not hit.any():
        return False
    where = a0[:, None] + t[..., None] * d[:, None]
    pts = where[hit]
    if ignore_near is not None and len(ignore_near):
        near = np.linalg.norm(pts[:, None] - np.asarray(ignore_near)[None], axis=2).min(axis=1)
        pts = pts[near > tol]
    return len(pts) > 0


def refine(image: np.ndarray, points: np.ndarray, neighbours: list[np.ndarray] = (), *,
           alpha: float = 0.01, beta: float = 0.5, gamma: float = 0.01, w_edge: float = 1.0,
           blur: float = 1.5, max_px_move: float = 1.0, iterations: int = 200,
           margin: float = 1.0) -> np.ndarray:
    """The line moved onto the photo's edges by an active contour, never crossing a neighbour.

    image: RGB or grey. Open lines keep their ends (fixed boundary), closed lines are periodic.
    After the snake, each point whose move from its start would cross a neighbouring line stops
    `margin` px short of it; if the resulting line still crosses a neighbour, the offending points
    go back to where they started.
    """
    from skimage.filters import gaussian
    from skimage.segmentation import active_contour
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return pts.copy()
    img = np.asarray(image, dtype=np.float64)
    grey = img.mean(axis=2) if img.ndim == 3 else img
    grey = gaussian(grey / max(grey.max(), 1.0), sigma=blur)
    closed = is_closed(pts)
    body = pts[:-1] if closed else pts
    snake = active_contour(grey, body[:, ::-1], alpha=alpha, beta=beta, gamma=gamma,
                           w_edge=w_edge, max_px_move=max_px_move, max_num_iter=iterations,
                           boundary_condition="periodic" if closed else "fixed")[:, ::-1]
    out = np.vstack([snake, snake[:1]]) if closed else snake
    if not closed:
        out[0], out[-1] = pts[0], pts[-1]
    segs = [np.asarray(n, dtype=np.float64) for n in neighbours if len(n) >= 2]
    if segs:
        q0 = np.concatenate([s[:-1] for s in segs])
        q1 = np.concatenate([s[1:] for s in segs])
        move = out - pts
        t = _segments_cross(pts, out, q0, q1)
        length = np.maximum(np.linalg.norm(move, axis=1), 1e-9)
        t = np.where(t < 1.0, np.maximum(t - margin / length, 0.0), 1.0)
        out = pts + move * t[:, None]
        ends = np.vstack([pts[[0, -1]]] + [s[[0, -1]] for s in segs])
        for _ in range(len(out)):  # put back the points of any crossing segment, worst first
            bad = [i for i in range(len(out) - 1)
                   if any(polylines_cross(out[i:i + 2], s, ends) for s in segs)]
            if not bad:
                break
            for i in bad:
                out[i], out[i + 1] = pts[i], pts[i + 1]
    return out


def neighbours_of(features: FaceFeatures, name: str) -> list[np.ndarray]:
    """Every other line of the features (the lines `name` must not cross)."""
    return [line.points for n, line in features.lines.items() if n != name]


def snap_line(name: str, line: FeatureLine, image: np.ndarray, features: FaceFeatures) -> FeatureLine:
    """The studio's "snap to image": refine the line, keep it off the other lines, new controls."""
    pts = refine(image, line.points, neighbours_of(features, name))
    return FeatureLine(pts, control_points(name, pts))


# --- mirroring ----------------------------------------------------------------------------------
def face_axis(features: FaceFeatures) -> tuple[np.ndarray, np.ndarray]:
    """(a point on, unit direction of) the face's vertical axis: the perpendicular bisector of the
    eye centres, or the vertical through the nose / Head when an eye is missing."""
    from core.face.align import eye_centres
    try:
        r, l = eye_centres(features)
        d = l - r
        if np.hypot(*d) > 1e-9:
            d = d / np.hypot(*d)
            return (r + l) / 2, np.array([-d[1], d[0]])
    except ShowFaceError:
        pass
    for n in ("Nose", "Head"):
        if n in features.lines:
            return features.lines[n].points.mean(axis=0), np.array([0.0, 1.0])
    raise ShowFaceError("cannot find the face's axis: mark the eyes or the nose first")


def mirror_points(points: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Points reflected about the line through origin along direction."""
    p = np.asarray(points, dtype=np.float64) - origin
    along = (p @ direction)[:, None] * direction
    return origin + 2 * along - p


def mirror_line(features: FaceFeatures, name: str) -> tuple[str, FeatureLine]:
    """The named Left… (or Right…) line reflected to the other side: (its new name, the line),
    reversed so it still runs image left to right, controls recomputed."""
    from core.face.align import swap_side
    other = swap_side(name)
    if other == name:
        raise ShowFaceError(f"{name} has no other side to mirror to")
    if name not in features.lines:
        raise ShowFaceError(f"{name} is not marked yet, so there is nothing to mirror")
    origin, direction = face_axis(features)
    pts = mirror_points(features.lines[name].points, origin, direction)[::-1].copy()
    return other, FeatureLine(pts, control_points(other, pts))


# --- hit-testing for an editor --------------------------------------------------------------------
def nearest_point(features: FaceFeatures, xy, max_dist: float = np.inf,
                  lines: list[str] | None = None) -> tuple[str, int, float] | None:
    """(line name, point index, distance) of the line point nearest xy, or None beyond max_dist."""
    xy = np.asarray(xy, dtype=np.float64)
    best = None
    for n in lines or list(features.lines):
        if n not in features.lines:
            continue
        d = np.linalg.norm(features.lines[n].points - xy, axis=1)
        i = int(np.argmin(d))
        if d[i] <= max_dist and (best is None or d[i] < best[2]):
            best = (n, i, float(d[i]))
    return best


def nearest_segment(points: np.ndarray, xy) -> tuple[int, float, float]:
    """(i, t, distance): xy's nearest place on the polyline is points[i] + t (points[i+1]-points[i])."""
    p = np.asarray(points, dtype=np.float64)
    xy = np.asarray(xy, dtype=np.float64)
    a, b = p[:-1], p[1:]
    ab = b - a
    t = np.clip(np.sum((xy - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0, 1)
    d = np.linalg.norm(a + t[:, None] * ab - xy, axis=1)
    i = int(np.argmin(d))
    return i, float(t[i]), float(d[i])


def insert_point(line: FeatureLine, xy) -> tuple[FeatureLine, int]:
    """The line with xy inserted into its nearest segment; returns (line, new point's index).
    Control indices after the insertion shift by one."""
    i, _, _ = nearest_segment(line.points, xy)
    k = i + 1
    pts = np.insert(line.points, k, np.asarray(xy, dtype=np.float64), axis=0)
    control = [c + 1 if c >= k else c for c in line.control]
    return FeatureLine(pts, control), k


def delete_point(line: FeatureLine, index: int) -> FeatureLine:
    """The line without point `index` (a line keeps at least two points). A deleted control
    point moves to its neighbour; the ends stay controls."""
    n = len(line.points)
    if n <= 2:
        raise ShowFaceError("a feature line needs at least two points; delete the line instead")
    if not 0 <= index < n:
        raise ShowFaceError(f"no point {index} on this line (it has {n})")
    pts = np.delete(line.points, index, axis=0)
    control = sorted({min(c - 1 if c > index else c, n - 2) for c in line.control})
    if line.control:
        control = sorted(set(control) | {0, n - 2})
    return FeatureLine(pts, control)

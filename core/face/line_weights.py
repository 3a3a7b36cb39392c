"""The weights of grid nodes on feature lines (used by the FIX warp's precomputation): a line's
segments, its soft closest point, the crossing of a ray from the node, and the interpolation
between the two lines of a feature island (eq. 4.13)."""
from __future__ import annotations

import numpy as np


def line_segments(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segment endpoints and their vertex indices; a line whose ends meet is closed."""
    n = len(points)
    ia = np.arange(n - 1)
    step = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if n > 3 and np.linalg.norm(points[0] - points[-1]) < 1.5 * max(step.mean(), 1e-9):
        ia = np.arange(n)
    ib = (ia + 1) % n
    return ia, ib, step


def closest_on_line(nodes: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Soft closest point of a line for each node: (distance (n,), vertex weights (n, k)).

    Segments are weighted by exp(-(d - dmin)/tau) with tau growing with the distance: near the
    line this is the closest point; farther away it averages a neighbourhood (the thesis's
    smoothing), and it never jumps where two parts of the line are equally close.
    """
    ia, ib, _ = line_segments(points)
    a, b = points[ia], points[ib]
    ab = b - a
    len2 = np.maximum((ab ** 2).sum(1), 1e-12)
    rel = nodes[:, None, :] - a[None]
    t = np.clip((rel * ab[None]).sum(-1) / len2, 0.0, 1.0)
    dist = np.linalg.norm(rel - t[..., None] * ab[None], axis=-1)
    dmin = dist.min(axis=1)
    tau = 1.0 + 0.3 * dmin
    k = np.exp(-(dist - dmin[:, None]) / tau[:, None])
    k[k < 1e-3] = 0.0
    k /= k.sum(axis=1, keepdims=True)
    w = np.zeros((len(nodes), len(points)))
    np.add.at(w.T, ia, (k * (1 - t)).T)
    np.add.at(w.T, ib, (k * t).T)
    return dmin, w


def ray_hit(nodes: np.ndarray, points: np.ndarray, direction: tuple[int, int]
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nearest crossing of the line by a ray from each node: (distance, taper, weights).

    Distance is inf where the ray misses. An open line's crossings fade out near its ends
    (taper), so the weight does not jump where a ray starts to miss.
    """
    ia, ib, step = line_segments(points)
    a, b = points[ia], points[ib]
    ax = 0 if direction[0] == 0 else 1  # the coordinate the ray keeps fixed
    along = 1 - ax
    sign = direction[along]
    ca, cb = a[:, ax], b[:, ax]
    c = nodes[:, ax:ax + 1]
    den = cb - ca
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (c - ca[None]) / den[None]
    ok = (den[None] != 0) & (t >= 0) & (t <= 1)
    t = np.where(ok, t, 0.0)
    hit = a[None, :, along] + t * (b - a)[None, :, along]
    dist = (hit - nodes[:, along:along + 1]) * sign
    dist = np.where(ok & (dist >= 0), dist, np.inf)
    j = np.argmin(dist, axis=1)
    rows = np.arange(len(nodes))
    d = dist[rows, j]
    tj = np.nan_to_num(t[rows, j])
    w = np.zeros((len(nodes), len(points)))
    miss = ~np.isfinite(d)
    w[rows, ia[j]] += np.where(miss, 0, 1 - tj)
    w[rows, ib[j]] += np.where(miss, 0, tj)
    closed = len(ia) == len(points)
    if closed:
        taper = np.ones(len(nodes))
    else:
        arc = np.concatenate([[0.0], np.cumsum(step)])
        s = arc[ia[j]] + tj * step[ia[j]]
        total = max(arc[-1], 1e-9)
        taper = np.clip(np.minimum(s, total - s) / (0.12 * total), 0.0, 1.0)
    return d, np.where(miss, 0.0, taper), w


def island_weights(nodes: np.ndarray, upper: np.ndarray, lower: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 4.13 for nodes between two lines: (inside mask, upper weights, lower weights)."""
    def column(points):
        order = np.argsort(points[:, 0], kind="stable")
        xs = points[order, 0]
        y = np.interp(nodes[:, 0], xs, points[order, 1])
        pos = np.interp(nodes[:, 0], xs, np.arange(len(xs)))
        i0 = np.floor(pos).astype(int)
        i1 = np.minimum(i0 + 1, len(xs) - 1)
        f = pos - i0
        w = np.zeros((len(nodes), len(points)))
        rows = np.arange(len(nodes))
        np.add.at(w, (rows, order[i0]), 1 - f)
        np.add.at(w, (rows, order[i1]), f)
        return y, w, xs[0], xs[-1]

    yu, wu, u0, u1 = column(upper)
    yl, wl, l0, l1 = column(lower)
    x, y = nodes[:, 0], nodes[:, 1]
    inside = (x >= max(u0, l0)) & (x <= min(u1, l1)) & (y >= yu) & (y <= yl) & (yl - yu > 1e-6)
    f = np.where(inside, (y - yu) / np.maximum(yl - yu, 1e-6), 0.0)
    return inside, wu * (1 - f)[:, None], wl * f[:, None]

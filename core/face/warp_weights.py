"""The FIX warp's precomputed weights (thesis §4.5, eq. 4.13-4.14): a sparse matrix W (coarse
grid nodes × feature points) giving each node's forward displacement as a fixed linear
combination of the feature points' displacements —
  * nodes in a feature island interpolate the lines above and below (eq. 4.13, with the weights
    the right way round: the nearer line weighs more);
  * nodes in a face patch take an inverse-distance-weighted average of the closest points of the
    patch's features (eq. 4.14 with 1/d² weights; the printed formula weights by distance), the
    patch memberships blurred so the field is smooth across patch borders;
  * the field fades to zero from the features' hull to the image border, which stays fixed,
    and below the face within a neck's length of the chin (the body does not turn or nod);
  * a smooth membrane correction (K) makes the bilinearly interpolated grid hit the feature
    points, which the coarse grid alone misses where features are closer than a cell.
"""
from __future__ import annotations

import cv2
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from core.face.displacements import feature_layout
from core.face.features import FaceFeatures
from core.face.regions import (HEAD_RAYS, PATCH_FEATURES, PATCH_NAMES, closest_on_line, face_frame,
                               face_levels, island_weights, islands, patch_labels, ray_hit)

# a weight below PRUNE moves a node by under 0.05 px for a 25 px feature displacement
PRUNE = 2e-3


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def build_weights(features: FaceFeatures, size: tuple[int, int], grid_step: int
                  ) -> tuple[sp.csr_matrix, np.ndarray, tuple[int, int]]:
    """The sparse W (grid nodes × feature points) for an image of `size` (width, height), and
    the membrane operator K (nodes × points) that spreads residuals at the feature points."""
    width, height = size
    gw, gh = -(-width // grid_step) + 2, -(-height // grid_step) + 2  # one ring beyond the image
    gx = (np.arange(gw) - 1 + 0.5) * grid_step - 0.5
    gy = (np.arange(gh) - 1 + 0.5) * grid_step - 0.5
    nodes = np.stack(np.meshgrid(gx, gy), -1).reshape(-1, 2)
    pts = features.all_points()
    layout = feature_layout(features)
    n, npts = len(nodes), len(pts)

    # each patch feature: its distance to every node and its vertex weights
    sources: dict[str, tuple[np.ndarray, np.ndarray, slice]] = {}
    for name, line in features.lines.items():
        sources[name] = (*closest_on_line(nodes, line.points), layout[name])
    for name, p in features.points.items():
        w = np.ones((n, 1))
        sources[name] = (np.linalg.norm(nodes - p, axis=1), w, layout[name])
    if "Head" in features.lines:
        for ray, direction in HEAD_RAYS.items():
            d, taper, w = ray_hit(nodes, features.lines["Head"].points, direction)
            sources[ray] = (np.where(taper > 0, d, np.inf), w * taper[:, None], layout["Head"])

    iod = face_frame(features).iod
    labels = patch_labels(features, nodes).reshape(gh, gw)
    sigma = max(0.15 * iod / grid_step, 0.8)
    member = np.stack([cv2.GaussianBlur((labels == i).astype(np.float64), (0, 0), sigma)
                       for i in range(len(PATCH_NAMES))], -1).reshape(n, -1)
    member /= np.maximum(member.sum(1, keepdims=True), 1e-12)

    eps2 = (0.25 * grid_step) ** 2
    W = np.zeros((n, npts))
    for pi, patch in enumerate(PATCH_NAMES):
        rows = member[:, pi] > 1e-4
        if not rows.any():
            continue
        names = [f for f in PATCH_FEATURES[patch] if f in sources] or list(features.lines)
        idw = []
        for f in names:
            d = sources[f][0][rows]
            taper = np.ones_like(d) if f not in HEAD_RAYS else np.isfinite(d).astype(float)
            idw.append(np.where(np.isfinite(d), taper / (np.where(np.isfinite(d), d, 0) ** 2 + eps2), 0.0))
        idw = np.stack(idw, 1)
        total = idw.sum(1, keepdims=True)
        coef = member[rows, pi:pi + 1] * idw / np.maximum(total, 1e-300)
        for k, f in enumerate(names):
            _, vw, sl = sources[f]
            W[np.ix_(rows, np.arange(sl.start, sl.stop))] += coef[:, k:k + 1] * vw[rows]
    # head rays carry their taper inside the vertex weights: restore unit row sums
    W /= np.maximum(W.sum(1, keepdims=True), 1e-12)

    for isl in islands(features):
        inside, wu, wl = island_weights(nodes, features.lines[isl.upper].points,
                                      features.lines[isl.lower].points)
        if inside.any():
            W[inside] = 0.0
            su, sl_ = layout[isl.upper], layout[isl.lower]
            W[np.ix_(inside, np.arange(su.start, su.stop))] += wu[inside]
            W[np.ix_(inside, np.arange(sl_.start, sl_.stop))] += wl[inside]

    fade = _fade(nodes, features, size, grid_step)
    W *= fade[:, None]
    K = _membrane(pts, (gh, gw), grid_step, fade)
    W += K @ (np.eye(len(pts)) - bilinear_matrix(pts, (gh, gw), grid_step) @ W)
    # drop negligible weights, keeping each row's sum (a rigid shift stays rigid)
    # (a weight below PRUNE moves a node by under 0.05 px for a 25 px feature displacement)
    sums = W.sum(1, keepdims=True)
    W[np.abs(W) < PRUNE] = 0.0
    kept = W.sum(1, keepdims=True)
    W *= np.where(np.abs(kept) > 0.5 * np.abs(sums), sums / np.where(kept == 0, 1.0, kept), 1.0)
    return sp.csr_matrix(W.astype(np.float32)), K.astype(np.float32), (gh, gw)


def bilinear_matrix(xy: np.ndarray, grid_shape: tuple[int, int], grid_step: int) -> sp.csr_matrix:
    """The (len(xy) × nodes) matrix that interpolates a coarse-grid field bilinearly at xy."""
    gh, gw = grid_shape
    f = (xy + 0.5) / grid_step - 0.5 + 1
    f[:, 0] = np.clip(f[:, 0], 0, gw - 1.001)
    f[:, 1] = np.clip(f[:, 1], 0, gh - 1.001)
    i0 = np.floor(f).astype(int)
    t = f - i0
    rows = np.repeat(np.arange(len(xy)), 4)
    cols, vals = [], []
    for dy in (0, 1):
        for dx in (0, 1):
            cols.append((i0[:, 1] + dy) * gw + i0[:, 0] + dx)
            vals.append((t[:, 0] if dx else 1 - t[:, 0]) * (t[:, 1] if dy else 1 - t[:, 1]))
    cols = np.stack(cols, 1).ravel()
    vals = np.stack(vals, 1).ravel()
    return sp.csr_matrix((vals, (rows, cols)), shape=(len(xy), gh * gw))


def _grid_laplacian(grid_shape: tuple[int, int]) -> sp.csr_matrix:
    gh, gw = grid_shape
    def second_diff(n):
        return sp.diags([np.ones(n - 1), -2 * np.ones(n), np.ones(n - 1)], [-1, 0, 1])
    return (sp.kron(sp.eye(gh), second_diff(gw)) + sp.kron(second_diff(gh), sp.eye(gw))).tocsr()


def _membrane(pts: np.ndarray, grid_shape: tuple[int, int], grid_step: int, fade: np.ndarray
              ) -> np.ndarray:
    """K (nodes × points): the smooth nodal field whose bilinear interpolation at the points
    best matches given residuals there (least squares with a Laplacian penalty, pinned to zero
    where the fade is zero, i.e. at the image border).

    The coarse grid cannot follow features closer than a cell; K spreads what it misses.
    """
    A = bilinear_matrix(pts, grid_shape, grid_step)
    L = _grid_laplacian(grid_shape)
    pin = sp.diags(1e3 * (fade <= 0) + 1e-4)
    M = (A.T @ A + 0.05 * (L.T @ L) + pin).tocsc()
    return splu(M).solve(np.asarray(A.T.todense()))


# The neck's length below the chin (IOD units) over which the field falls to zero there: the body
# does not move with the head (a turn or nod must not drag the collar along).
NECK = 0.8


def _fade(nodes: np.ndarray, features: FaceFeatures, size: tuple[int, int], grid_step: int
          ) -> np.ndarray:
    """1 inside the features' hull, falling smoothly to exactly 0 a grid step from the border
    — and, below the face, within NECK of the chin."""
    width, height = size
    pts = features.all_points()
    hull = cv2.convexHull(pts.astype(np.float32)).reshape(-1, 2)
    mask = np.full((height, width), 255, np.uint8)
    cv2.fillConvexPoly(mask, np.round(hull).astype(np.int32), 0)
    outside = cv2.distanceTransform(mask, cv2.DIST_L2, 5)
    xi = np.clip(np.round(nodes[:, 0]).astype(int), 0, width - 1)
    yi = np.clip(np.round(nodes[:, 1]).astype(int), 0, height - 1)
    d_hull = outside[yi, xi].astype(np.float64)
    d_border = np.minimum.reduce([nodes[:, 0], nodes[:, 1], width - 1 - nodes[:, 0],
                                  height - 1 - nodes[:, 1]]) - grid_step
    d_border = np.clip(d_border, 0.0, None)
    reach = d_border + d_hull  # the fade's length: to the border ...
    frame = face_frame(features)
    v = frame.to_face(nodes)[:, 1]
    v_chin = float(frame.to_face(pts)[:, 1].max())
    v_mouth = face_levels(features, frame).mouth_mid
    below = _smoothstep((v - v_mouth) / max(v_chin - v_mouth, 1e-6))
    reach = reach * (1 - below) + np.minimum(reach, NECK * frame.iod) * below  # ... or the neck
    return _smoothstep(1.0 - d_hull / np.maximum(reach, 1e-9))

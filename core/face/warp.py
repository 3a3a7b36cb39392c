"""The FIX warp (thesis §4.5): inverse mapping driven by the feature points.

Precomputed once per (base image, base features): a sparse matrix W (coarse grid nodes × feature
points) giving each node's forward displacement as a fixed linear combination of the feature
points' displacements —
  * nodes in a feature island interpolate the lines above and below (eq. 4.13, with the weights
    the right way round: the nearer line weighs more);
  * nodes in a face patch take an inverse-distance-weighted average of the closest points of the
    patch's features (eq. 4.14 with 1/d² weights; the printed formula weights by distance), the
    patch memberships blurred so the field is smooth across patch borders;
  * the field fades to zero from the features' hull to the image border, which stays fixed,
    and below the face within a neck's length of the chin (the body does not turn or nod);
  * a smooth membrane correction (K) makes the bilinearly interpolated grid hit the feature
    points, which the coarse grid alone misses where features are closer than a cell.
Per frame: d = target − base, made consistent (core.face.regions.TargetGuard: the outline gives
way where it would cross the eyes, brows, nose or lips) → F = W @ d on the base-side grid → the
backward field B with x = s + F(s) by fixed-point steps (Newton where they do not converge) → the misses at the
target points spread by K → folds smoothed away → upsampled → one cv2.remap.
"""
from __future__ import annotations

import threading

import cv2
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from core.errors import ShowFaceError
from core.face.features import LINE_NAMES, POINT_NAMES, FaceFeatures
from core.face.newareas import fill_mouth, mouth_split, split_mouth_map
from core.face.regions import (HEAD_RAYS, PATCH_FEATURES, PATCH_NAMES, TargetGuard, closest_on_line,
                               face_frame, face_levels, island_weights, islands, patch_labels,
                               ray_hit)

FIXED_POINT_STEPS = 6
NEWTON_STEPS = 3
TARGET_CORRECTIONS = 2
PRUNE = 2e-3
# grid cells around the moving nodes that the per-frame box adds to the frame's largest
# displacement (the bilinear reach, the fixed point's overshoot, the fold smoothing's 5x5 blur)
BOX_MARGIN = 4


def feature_layout(features: FaceFeatures) -> dict[str, slice]:
    """Where each line's / point's coordinates sit in `features.all_points()`."""
    out, at = {}, 0
    for n in LINE_NAMES:
        if n in features.lines:
            k = len(features.lines[n].points)
            out[n] = slice(at, at + k)
            at += k
    for n in POINT_NAMES:
        if n in features.points:
            out[n] = slice(at, at + 1)
            at += 1
    return out


def displacements(base: FaceFeatures, target: FaceFeatures) -> np.ndarray:
    """target − base for every base feature point (N, 2); a line the target lacks stays put."""
    d = np.zeros((len(base.all_points()), 2))
    for name, sl in feature_layout(base).items():
        if name in base.lines:
            if name not in target.lines:
                continue
            a, b = base.lines[name].points, target.lines[name].points
            if a.shape != b.shape:
                raise ShowFaceError(
                    f"target line {name} has {len(b)} points, the base has {len(a)}",
                    hint="make target features from the base with an FTF (same points per line)")
            d[sl] = b - a
        elif name in target.points:
            d[sl] = target.points[name] - base.points[name]
    return d


def target_points(base: FaceFeatures, target: FaceFeatures) -> np.ndarray:
    """The target position of every base feature point (a line the target lacks stays put)."""
    return base.all_points() + displacements(base, target)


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


def _product_form(M: sp.csr_matrix):
    """M as it multiplies fastest: dense when small and filled in, else sparse."""
    size = M.shape[0] * M.shape[1]
    return M.toarray() if size <= 600_000 and M.nnz > 0.1 * size else M


def bilinear(field: np.ndarray, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    """field (gh, gw, C) at fractional indices, clamped at the edge. Exact in float, unlike
    cv2.remap, whose 1/32-cell coordinate steps are a quarter pixel on an 8-pixel grid."""
    gh, gw = field.shape[:2]
    ix = np.clip(ix, 0, gw - 1.0001).astype(np.float32)
    iy = np.clip(iy, 0, gh - 1.0001).astype(np.float32)
    x0, y0 = ix.astype(np.intp), iy.astype(np.intp)
    fx = (ix - x0.astype(np.float32))[..., None]
    fy = (iy - y0.astype(np.float32))[..., None]
    flat = field.reshape(gh * gw, -1)
    i00 = y0 * gw + x0
    top = flat[i00] * (1 - fx) + flat[i00 + 1] * fx
    bottom = flat[i00 + gw] * (1 - fx) + flat[i00 + gw + 1] * fx
    return top * (1 - fy) + bottom * fy


class FixWarper:
    """Warps one base image to any target features of the same structure.

    Per frame only the grid box where the field can be non-zero is computed (the nodes that
    have pruned weights, widened by the frame's largest displacement), and only its pixels are
    remapped: elsewhere the map is the identity and the image is copied.
    """

    def __init__(self, image: np.ndarray, features: FaceFeatures, grid_step: int = 8,
                 mouth_image: np.ndarray | None = None):
        image = np.asarray(image)
        if image.ndim not in (2, 3) or image.shape[0] < 2 or image.shape[1] < 2:
            raise ShowFaceError(f"the base image must be H×W or H×W×3, got shape {image.shape}")
        if grid_step < 1:
            raise ShowFaceError(f"grid_step must be at least 1, got {grid_step}")
        self.image = np.ascontiguousarray(image)
        self.features = features
        self.grid_step = int(grid_step)
        h, w = image.shape[:2]
        self.size = (w, h)
        self.base_points = features.all_points()
        self._layout = feature_layout(features)
        self.guard = TargetGuard(features, self._layout)
        self.W, self.K, (gh, gw) = build_weights(features, self.size, self.grid_step)
        K = self.K.copy()
        K[np.abs(K) < PRUNE] = 0.0  # a 25 px miss spread by under 0.05 px is dropped
        Kp = sp.csr_matrix(K)
        self.grid_shape = (gh, gw)
        s = self.grid_step
        gx = (np.arange(gw) - 1 + 0.5) * s - 0.5
        gy = (np.arange(gh) - 1 + 0.5) * s - 0.5
        self._nodes = np.stack(np.meshgrid(gx, gy), -1).astype(np.float32)  # (gh, gw, 2)
        # coarse index of a pixel position: (x + 0.5)/s - 0.5 + 1
        self._to_index = (np.float32(1.0 / s), np.float32(0.5 / s + 0.5))
        self._index_nodes = self._nodes * self._to_index[0] + self._to_index[1]
        # the nodes a displacement can move: outside them W and K rows are zero after pruning
        moving = ((np.diff(self.W.indptr) > 0) | (np.diff(Kp.indptr) > 0)).reshape(gh, gw)
        rows, cols = np.nonzero(moving)
        if len(rows):
            self._support = (int(rows.min()), int(rows.max()) + 1, int(cols.min()), int(cols.max()) + 1)
        else:
            self._support = (0, 0, 0, 0)
        r0, r1, c0, c1 = self._support
        box_rows = (np.arange(r0, r1)[:, None] * gw + np.arange(c0, c1)[None, :]).ravel()
        # the products on the support box, in the faster form (dense when filled in)
        self._W_box = _product_form(self.W[box_rows])
        self._K_box = _product_form(Kp[box_rows])
        # the identity map on the upsampled grid: the image and one ring of cells around it
        self._ident = np.stack(np.meshgrid(np.arange(gw * s, dtype=np.float32) - s,
                                           np.arange(gh * s, dtype=np.float32) - s), -1)
        self._buffers = threading.local()  # one full-resolution map per thread, reused
        # lips already apart in the base: its mouth's inside is split, not stretched
        self.mouth = mouth_split(self.image, features)
        self.mouth_image = mouth_image

    # --- the coarse field ----------------------------------------------------------------
    def _displacements(self, target: FaceFeatures) -> np.ndarray:
        return self.guard(displacements(self.features, target))

    def forward_field(self, target: FaceFeatures, d: np.ndarray | None = None) -> np.ndarray:
        """Base-side coarse displacement F (gh, gw, 2): where each base point goes."""
        if d is None:
            d = self._displacements(target)
        r0, r1, c0, c1 = self._support
        F = np.zeros((*self.grid_shape, 2), np.float32)
        F[r0:r1, c0:c1] = (self._W_box @ d.astype(np.float32)).reshape(r1 - r0, c1 - c0, 2)
        return F

    def _box(self, d: np.ndarray, F_support: np.ndarray, target: FaceFeatures
             ) -> tuple[int, int, int, int]:
        """The grid box this frame's backward field can be non-zero in: the support widened by
        the largest displacement (the fixed point samples that far) and a few cells for the
        bilinear reach and the fold smoothing, and holding the target's lips (the mouth split
        rewrites the map there)."""
        gh, gw = self.grid_shape
        r0, r1, c0, c1 = self._support
        if r1 <= r0:
            return 0, 0, 0, 0
        reach = max(float(np.abs(F_support).max(initial=0.0)), float(np.abs(d).max(initial=0.0)))
        m = BOX_MARGIN + int(np.ceil(reach / self.grid_step))
        r0, r1, c0, c1 = max(r0 - m, 0), min(r1 + m, gh), max(c0 - m, 0), min(c1 + m, gw)
        lips = [line.points for name, line in target.lines.items() if "Lip" in name]
        if lips:
            lo, hi = np.concatenate(lips).min(0), np.concatenate(lips).max(0)
            (lc0, lr0), (lc1, lr1) = ((lo + 0.5) / self.grid_step).astype(int), \
                ((hi + 0.5) / self.grid_step).astype(int) + 3
            r0, r1 = max(min(r0, lr0), 0), min(max(r1, lr1), gh)
            c0, c1 = max(min(c0, lc0), 0), min(max(c1, lc1), gw)
        return r0, r1, c0, c1

    @staticmethod
    def _sample(F: np.ndarray, index: np.ndarray, B: np.ndarray, scale: np.float32,
                at: np.ndarray) -> np.ndarray:
        """F at the points x + B(x) of the coarse grid (cv2.remap: to 1/32 of a cell)."""
        cv2.scaleAdd(B, float(scale), index, dst=at)
        return cv2.remap(F, at, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

    def _newton(self, F: np.ndarray, B: np.ndarray, nodes: np.ndarray, xy: np.ndarray,
                origin: np.ndarray) -> np.ndarray:
        """Newton steps on s + F(s) = x at the nodes (a boolean grid) where the fixed point has
        not converged: it converges slowly, or diverges, where the warp stretches (an opening
        mouth, a turned head's appearing side). xy: the nodes' pixel positions; origin: the
        box's first grid index (x, y)."""
        g = 1.0 / self.grid_step
        scale, shift = self._to_index
        x = xy[nodes]
        b = B[nodes]
        limit = 2.0 * self.grid_step
        # the Jacobian only where the steps can sample it: each step moves at most `limit`
        # (2 cells), central differences need a node more
        at = (x + b) * scale + shift - origin
        reach = int(np.ceil(NEWTON_STEPS * limit * scale)) + 2
        lo = np.maximum(np.floor(at.min(0)).astype(int) - reach, 0)
        hi = np.minimum(np.floor(at.max(0)).astype(int) + reach + 2, [F.shape[1], F.shape[0]])
        Fl = F[lo[1]:hi[1], lo[0]:hi[0]]
        dFx_dy, dFx_dx = np.gradient(Fl[..., 0])
        dFy_dy, dFy_dx = np.gradient(Fl[..., 1])
        # F and its Jacobian side by side: one interpolation a step
        FJ = np.concatenate([Fl, 1 + dFx_dx[..., None] * g, dFx_dy[..., None] * g,
                             dFy_dx[..., None] * g, 1 + dFy_dy[..., None] * g], -1).astype(np.float32)
        start = origin + lo.astype(np.float32)
        for _ in range(NEWTON_STEPS):
            at = (x + b) * scale + shift - start
            fj = bilinear(FJ, at[:, 0], at[:, 1])
            r, j = b + fj[:, :2], fj[:, 2:]
            det = j[:, 0] * j[:, 3] - j[:, 1] * j[:, 2]
            ok = det > 0.05
            det = np.where(ok, det, 1.0)
            step = np.stack([np.where(ok, (j[:, 3] * r[:, 0] - j[:, 1] * r[:, 1]) / det, r[:, 0]),
                             np.where(ok, (j[:, 0] * r[:, 1] - j[:, 2] * r[:, 0]) / det, r[:, 1])], -1)
            norm = np.sqrt((step ** 2).sum(-1, keepdims=True))
            b = b - step * np.minimum(1.0, limit / np.maximum(norm, 1e-9))
        B = B.copy()
        B[nodes] = b
        return B

    def _backward_box(self, target: FaceFeatures):
        """(B, box): the destination-side coarse backward displacement on the grid box
        (r0, r1, c0, c1); x + B(x) is the source point, and B is zero outside the box."""
        d = self._displacements(target)
        r0, r1, c0, c1 = self._support
        Fs = (self._W_box @ d.astype(np.float32)).reshape(r1 - r0, c1 - c0, 2)
        box = self._box(d, Fs, target)
        b0, b1, a0, a1 = box
        if b1 <= b0 or a1 <= a0:
            return np.zeros((0, 0, 2), np.float32), box
        F = np.zeros((b1 - b0, a1 - a0, 2), np.float32)
        F[r0 - b0:r1 - b0, c0 - a0:c1 - a0] = Fs
        scale, shift = self._to_index
        origin = np.array([a0, b0], np.float32)
        index = np.ascontiguousarray(self._index_nodes[b0:b1, a0:a1] - origin)
        at = np.empty_like(F)
        B = -F
        for _ in range(FIXED_POINT_STEPS):  # cv2.remap: fast, to a quarter pixel
            B = -self._sample(F, index, B, scale, at)
        Fb = self._sample(F, index, B, scale, at)
        r = np.abs(B + Fb)
        B = -Fb
        slow = (r[..., 0] > 0.5) | (r[..., 1] > 0.5)
        if slow.any():  # not converging here: Newton (the correction below is exact)
            B = self._newton(F, B, slow, self._nodes[b0:b1, a0:a1], origin)
        # the coarse B misses sharp changes between close features: spread the misses at the
        # target points (K is built at the base points, close enough to correct in two steps)
        want = -d.astype(np.float32)
        qi = ((self.base_points + d) * scale + shift).astype(np.float32) - origin
        for _ in range(TARGET_CORRECTIONS):
            got = bilinear(B, qi[:, 0], qi[:, 1])
            B[r0 - b0:r1 - b0, c0 - a0:c1 - a0] += (self._K_box @ (want - got)).reshape(Fs.shape)
        return untangle(B, self.grid_step), box

    def coarse_backward(self, target: FaceFeatures) -> np.ndarray:
        """Destination-side coarse backward displacement B (gh, gw, 2): x + B(x) is the source
        point."""
        Bb, (b0, b1, a0, a1) = self._backward_box(target)
        B = np.zeros((*self.grid_shape, 2), np.float32)
        B[b0:b1, a0:a1] = Bb
        return B

    # --- the full-resolution map and the remap -------------------------------------------
    def _buffer(self) -> tuple[np.ndarray, list]:
        """This thread's map on the upsampled grid ((gh s, gw s, 2): the image and one ring of
        cells), the identity outside `dirty` (y0, y1, x0, x1 in its pixels)."""
        buf = getattr(self._buffers, "map", None)
        if buf is None:
            buf = self._buffers.map = self._ident.copy()
            self._buffers.dirty = [0, 0, 0, 0]
        return buf, self._buffers.dirty

    def _region_maps(self, target: FaceFeatures):
        """(map, region, gap): the backward map (h, w, 2) at full resolution (a view of this
        thread's buffer, valid until its next frame), the pixel region (y0, y1, x0, x1) outside
        which it is the identity, and the newly appeared band (MouthGap) of an opening mouth
        that the base already showed open (None: none)."""
        Bb, (b0, b1, a0, a1) = self._backward_box(target)
        s = self.grid_step
        gh, gw = self.grid_shape
        buf, dirty = self._buffer()
        Y0, Y1, X0, X1 = b0 * s, b1 * s, a0 * s, a1 * s  # grid node i covers pixels [i s, i s + s)
        py0, py1, px0, px1 = dirty
        if py1 > py0 and not (Y0 <= py0 and py1 <= Y1 and X0 <= px0 and px1 <= X1):
            buf[py0:py1, px0:px1] = self._ident[py0:py1, px0:px1]
        if Y1 > Y0 and X1 > X0:
            cv2.resize(self._nodes[b0:b1, a0:a1] + Bb, (X1 - X0, Y1 - Y0), dst=buf[Y0:Y1, X0:X1],
                       interpolation=cv2.INTER_LINEAR)
            # resize clamps in the outer half cell: at an inner box edge, where B is zero, the
            # map there is the identity (at the grid's edge the full grid clamps alike)
            e = s // 2
            for inner, sl in ((b0 > 0, np.s_[Y0:Y0 + e, X0:X1]), (b1 < gh, np.s_[Y1 - e:Y1, X0:X1]),
                              (a0 > 0, np.s_[Y0:Y1, X0:X0 + e]), (a1 < gw, np.s_[Y0:Y1, X1 - e:X1])):
                if inner and e:
                    buf[sl] = self._ident[sl]
        dirty[:] = [Y0, Y1, X0, X1]
        w, h = self.size
        m = buf[s:s + h, s:s + w]
        region = (max(Y0 - s, 0), min(Y1 - s, h), max(X0 - s, 0), min(X1 - s, w))
        gap = None if self.mouth is None else split_mouth_map(self.mouth, target, m[..., 0],
                                                               m[..., 1])
        return m, region, gap

    def _maps(self, target: FaceFeatures):
        """(map, gap): the backward map (h, w, 2) at full resolution (this thread's buffer),
        and the newly appeared band (MouthGap), as _region_maps."""
        m, _, gap = self._region_maps(target)
        return m, gap

    def _remap(self, m: np.ndarray, region: tuple[int, int, int, int]) -> np.ndarray:
        """The base remapped by m inside region, copied outside (where m is the identity).
        Fixed-point maps (CV_16SC2): what cv2.remap makes of float maps itself, made once."""
        out = self.image.copy()
        y0, y1, x0, x1 = region
        if y1 > y0 and x1 > x0:
            xy, frac = cv2.convertMaps(m[y0:y1, x0:x1], None, cv2.CV_16SC2)
            out[y0:y1, x0:x1] = cv2.remap(self.image, xy, frac, cv2.INTER_LINEAR,
                                          borderMode=cv2.BORDER_REPLICATE)
        return out

    def backward_map(self, target: FaceFeatures) -> tuple[np.ndarray, np.ndarray]:
        """(map_x, map_y) float32: the base pixel each destination pixel samples."""
        m, _ = self._maps(target)
        return np.ascontiguousarray(m[..., 0]), np.ascontiguousarray(m[..., 1])

    def warp(self, target: FaceFeatures) -> np.ndarray:
        """The warped base; a mouth that opens wider than the base's gets its newly appeared
        band between the upper teeth and the lower lip from the in-mouth image."""
        m, region, gap = self._region_maps(target)
        out = self._remap(m, region)
        if gap is not None:  # the output is ours: paint it in place
            fill_mouth(out, target, self.mouth_image, gap=gap, copy=False)
        return out

    def render(self, target: FaceFeatures, *, fill: bool = True,
               mouth_image: np.ndarray | None = None, openness: float | None = None,
               textures=(), enhance: "FixWarper | None" = None) -> np.ndarray:
        """One FIX frame: the warp, its stretched (newly appeared) areas taken from `enhance` (a
        FixWarper of a second photo, e.g. the head turned) when given, the opened mouth filled
        (the character's in-mouth image, or the generic one), then each (TextureChange,
        amount) in `textures` applied."""
        from core.face.newareas import enhance_hidden_side

        m, region, gap = self._region_maps(target)
        out = self._remap(m, region)
        if enhance is not None:
            out, _ = enhance_hidden_side(out, np.ascontiguousarray(m[..., 0]),
                                         np.ascontiguousarray(m[..., 1]), target, enhance)
        mouth_image = self.mouth_image if mouth_image is None else mouth_image
        if fill and self.mouth is not None and openness is None:
            # the base shows its own mouth: only the band that opens is new
            if gap is not None:
                fill_mouth(out, target, mouth_image, gap=gap, copy=False)
        elif fill:
            out = fill_mouth(out, target, mouth_image, openness)
        for change, amount in textures:
            out = change.apply(out, target, amount)
        return out


def _folded_nodes(D: np.ndarray, min_det: float) -> np.ndarray:
    """Nodes of grid cells whose mapped quad (identity + D, in cell units) has a corner with a
    Jacobian below min_det; all four corners positive keeps the bilinear cell one-to-one."""
    P = D.copy()
    P[..., 0] += np.arange(D.shape[1])[None, :]
    P[..., 1] += np.arange(D.shape[0])[:, None]
    ex = P[:, 1:] - P[:, :-1]  # (gh, gw-1, 2)
    ey = P[1:] - P[:-1]        # (gh-1, gw, 2)
    cross = lambda a, b: a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    corners = [cross(ex[:-1], ey[:, :-1]), cross(ex[:-1], ey[:, 1:]),
               cross(ex[1:], ey[:, :-1]), cross(ex[1:], ey[:, 1:])]
    cell_bad = np.min(corners, axis=0) < min_det
    bad = np.zeros(D.shape[:2], bool)
    for dy in (0, 1):
        for dx in (0, 1):
            bad[dy:dy + cell_bad.shape[0], dx:dx + cell_bad.shape[1]] |= cell_bad
    return bad


def untangle(B: np.ndarray, grid_step: int, min_det: float = 0.15, rounds: int = 12) -> np.ndarray:
    """Smooth the coarse backward field where it folds over (Jacobian det below min_det).

    Feature points that swap places (marking noise, e.g. IMM's nose-bridge tops against the eye
    corners in a turn) cannot all be met without a fold; a fold tears the image, a small miss
    at those points does not. Cheap: it works on the coarse grid, after the first round only
    around what the last round smoothed, and stops when nothing folds.
    """
    gh, gw = B.shape[:2]
    y0, y1, x0, x1 = 0, gh, 0, gw  # the window where a cell can fold
    for _ in range(rounds):
        bad = _folded_nodes(B[y0:y1, x0:x1] / grid_step, min_det)
        if not bad.any():
            break
        ys, xs = np.nonzero(bad)
        # the changed nodes (bad ones dilated by one) and the blur's 5x5 reach around them
        c0, c1 = max(y0 + ys.min() - 3, 0), min(y0 + ys.max() + 4, gh)
        d0, d1 = max(x0 + xs.min() - 3, 0), min(x0 + xs.max() + 4, gw)
        mask = np.zeros((c1 - c0, d1 - d0), np.uint8)
        mask[y0 + ys - c0, x0 + xs - d0] = 1
        mask = cv2.dilate(mask, np.ones((3, 3), np.uint8)).astype(bool)
        block = B[c0:c1, d0:d1]
        # inside the grid the blur reads only the block (2 nodes beyond the mask's reach);
        # at the grid's edge the block's edge is the grid's, replicated alike
        smooth = cv2.GaussianBlur(block, (5, 5), 1.0, borderType=cv2.BORDER_REPLICATE)
        B = B.copy()
        B[c0:c1, d0:d1] = np.where(mask[..., None], smooth, block)
        # cells touching a changed node can fold now
        y0, y1, x0, x1 = max(c0 + 1, 0), min(c1 - 1, gh), max(d0 + 1, 0), min(d1 - 1, gw)
    return B


def warp_image(image: np.ndarray, features: FaceFeatures, target: FaceFeatures,
               grid_step: int = 8) -> np.ndarray:
    """One-off warp of `image` from `features` to `target`."""
    return FixWarper(image, features, grid_step).warp(target)

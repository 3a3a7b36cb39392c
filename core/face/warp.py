"""The FIX warp (thesis §4.5): inverse mapping driven by the feature points.

Precomputed once per (base image, base features): the sparse weights W and the membrane
correction K (core.face.warp_weights).

Per frame: d = target − base, made consistent (core.face.target_guard.TargetGuard: the outline
gives way where it would cross the eyes, brows, nose or lips) → F = W @ d on the base-side grid
→ the backward field B with x = s + F(s) by fixed-point steps (Newton where they do not
converge, core.face.coarse_field) → the misses at the target points spread by K → folds smoothed
away → upsampled → one cv2.remap. All of it only on the grid box where the pruned weights can
move anything (outside it the map is the identity, exactly), with fixed-point maps.
"""
from __future__ import annotations

import threading

import cv2
import numpy as np
import scipy.sparse as sp

from core.errors import ShowFaceError
from core.face.coarse_field import bilinear, newton_inverse, untangle
from core.face.displacements import displacements, feature_layout, target_points  # noqa: F401
from core.face.features import FaceFeatures
from core.face.newareas import fill_mouth, mouth_split, split_mouth_map
from core.face.regions import TargetGuard
from core.face.warp_weights import PRUNE, bilinear_matrix, build_weights  # noqa: F401

FIXED_POINT_STEPS = 6
NEWTON_STEPS = 3
TARGET_CORRECTIONS = 2
# grid cells around the moving nodes that the per-frame box adds to the frame's largest
# displacement (the bilinear reach, the fixed point's overshoot, the fold smoothing's 5x5 blur)
BOX_MARGIN = 4


def _product_form(M: sp.csr_matrix):
    """M as it multiplies fastest: dense when small and filled in, else sparse."""
    size = M.shape[0] * M.shape[1]
    return M.toarray() if size <= 600_000 and M.nnz > 0.1 * size else M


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
        lip_rows = [np.arange(sl.start, sl.stop) for n, sl in self._layout.items() if "Lip" in n]
        self._lip_rows = np.concatenate(lip_rows) if lip_rows else None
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
        """target − base, made consistent; a target of the base's very structure (every frame
        of an animation) by one subtraction."""
        base = self.features
        same = (target.lines.keys() == base.lines.keys() and target.points.keys() == base.points.keys()
                and all(target.lines[n].points.shape == l.points.shape for n, l in base.lines.items()))
        d = target.all_points() - self.base_points if same else displacements(base, target)
        return self.guard(d)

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
        if self._lip_rows is not None and d.shape == self.base_points.shape:
            # the guard moves an estimated inner lip by under a lip's thickness: the margin holds it
            lips = [self.base_points[self._lip_rows] + d[self._lip_rows]]
        else:
            lips = [line.points for name, line in target.lines.items() if "Lip" in name]
        if lips:
            lo, hi = np.concatenate(lips).min(0), np.concatenate(lips).max(0)
            (lc0, lr0), (lc1, lr1) = np.floor((lo + 0.5) / self.grid_step).astype(int) - 1, \
                np.floor((hi + 0.5) / self.grid_step).astype(int) + 3
            r0, r1 = max(min(r0, lr0), 0), min(max(r1, lr1), gh)
            c0, c1 = max(min(c0, lc0), 0), min(max(c1, lc1), gw)
        return r0, r1, c0, c1

    @staticmethod
    def _sample(F: np.ndarray, index: np.ndarray, B: np.ndarray, scale: np.float32,
                at: np.ndarray) -> np.ndarray:
        """F at the points x + B(x) of the coarse grid (cv2.remap: to 1/32 of a cell)."""
        cv2.scaleAdd(B, float(scale), index, dst=at)
        return cv2.remap(F, at, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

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
            B = newton_inverse(F, B, slow, self._nodes[b0:b1, a0:a1], origin,
                               self.grid_step, NEWTON_STEPS)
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
            cv2.remap(self.image, xy, frac, cv2.INTER_LINEAR, dst=out[y0:y1, x0:x1],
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


def warp_image(image: np.ndarray, features: FaceFeatures, target: FaceFeatures,
               grid_step: int = 8) -> np.ndarray:
    """One-off warp of `image` from `features` to `target`."""
    return FixWarper(image, features, grid_step).warp(target)

"""The FIX warp's coarse backward field: exact bilinear sampling of a grid field, Newton steps
for the inversion where the fixed point does not converge, and the smoothing of fold-overs."""
from __future__ import annotations

import cv2
import numpy as np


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


def newton_inverse(F: np.ndarray, B: np.ndarray, nodes: np.ndarray, xy: np.ndarray,
                   origin: np.ndarray, grid_step: int, steps: int = 3) -> np.ndarray:
    """Newton steps on s + F(s) = x at the nodes (a boolean grid) where the fixed point has
    not converged: it converges slowly, or diverges, where the warp stretches (an opening
    mouth, a turned head's appearing side). F, B: forward and backward displacement on a grid
    box whose first node has grid index `origin` (x, y); xy: the box nodes' pixel positions."""
    g = 1.0 / grid_step
    scale, shift = np.float32(1.0 / grid_step), np.float32(0.5 / grid_step + 0.5)
    x = xy[nodes]
    b = B[nodes]
    limit = 2.0 * grid_step
    # the Jacobian only where the steps can sample it: each step moves at most `limit`
    # (2 cells), central differences need a node more
    at = (x + b) * scale + shift - origin
    reach = int(np.ceil(steps * limit * scale)) + 2
    lo = np.maximum(np.floor(at.min(0)).astype(int) - reach, 0)
    hi = np.minimum(np.floor(at.max(0)).astype(int) + reach + 2, [F.shape[1], F.shape[0]])
    Fl = F[lo[1]:hi[1], lo[0]:hi[0]]
    dFx_dy, dFx_dx = np.gradient(Fl[..., 0])
    dFy_dy, dFy_dx = np.gradient(Fl[..., 1])
    # F and its Jacobian side by side: one interpolation a step
    FJ = np.concatenate([Fl, 1 + dFx_dx[..., None] * g, dFx_dy[..., None] * g,
                         dFy_dx[..., None] * g, 1 + dFy_dy[..., None] * g], -1).astype(np.float32)
    start = origin + lo.astype(np.float32)
    for _ in range(steps):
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
    # a cell's corner Jacobian is (1 + a)(1 + d) - bc for neighbour differences a..d (cells):
    # with all of them below (1 - min_det) / 2 it exceeds min_det, and nothing can fold
    if B.size == 0 or max(float(np.abs(np.diff(B, axis=0)).max(initial=0.0)),
                          float(np.abs(np.diff(B, axis=1)).max(initial=0.0))) \
            < 0.5 * (1 - min_det) * grid_step:
        return B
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

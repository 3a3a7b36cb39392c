"""Newly appeared areas (thesis §4.5.3): the inside of an opened mouth and the hidden side of a
turned head.

The inverse warp fills every output pixel, but where the base photo has no data (inside a
closed mouth, the far cheek of a turned head) it stretches whatever is nearest. The mouth is
filled from an in-mouth image — the character's own, or the generic one in assets/generic —
normalized to the mouth's size, angle and light. A turned head takes the stretched region from a
second photo warped to the same target (the "enhance" alternative: the second warp only repairs
the primary one).
"""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures
from core.face.regions import mouth_interior
from core.paths import ASSETS

GENERIC_INMOUTH = ASSETS / "generic" / "inmouth.png"
# mean luminance of the generic image's teeth row, matched to the face's light
_GENERIC_SKIN_REFERENCE = 165.0
_GENERIC_SKIN_CHROMA = 0.35  # (max − min channel) / luma of typical skin


def generic_inmouth_image(width: int = 240, height: int = 120, seed: int = 3) -> np.ndarray:
    """A procedural open mouth (RGB uint8): upper teeth, dark cavity, tongue, lower teeth.

    Drawn from scratch (no photo), so it can be shipped with no terms; assets/generic/inmouth.png
    is this function's output.
    """
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    u = (x - width / 2) / (width / 2)  # -1..1 across
    v = y / height                       # 0 top .. 1 bottom
    depth = np.clip(1 - 0.6 * u ** 2, 0, 1)
    cavity = np.stack([70 - 40 * depth, 28 - 18 * depth, 26 - 16 * depth], -1)
    img = cavity + rng.normal(0, 2.0, cavity.shape)
    # upper teeth: a band along the top whose gums curve, teeth narrower towards the corners
    teeth_low = 0.30 + 0.05 * np.cos(u * np.pi / 2)
    upper = (v < teeth_low) & (np.abs(u) < 0.92)
    phase = np.arcsin(np.clip(u, -1, 1)) / (np.pi / 2) * 4.5  # ~9 visible teeth
    gap = np.abs(np.sin(np.pi * phase)) ** 24  # 1 between teeth
    shade = 1 - 0.45 * u ** 2 - 0.35 * (v / teeth_low) ** 4
    tooth = np.stack([226, 214, 192], -1) * (shade * (1 - 0.35 * gap))[..., None]
    img = np.where(upper[..., None], tooth, img)
    # tongue: a soft red mound rising from the bottom
    tongue = np.exp(-(u / 0.55) ** 2 - ((v - 0.95) / 0.22) ** 2)
    img = img * (1 - 0.8 * tongue[..., None]) + 0.8 * tongue[..., None] * np.array([150, 62, 64])
    # lower teeth: a thinner band at the bottom
    lower = (v > 0.86 - 0.04 * np.cos(u * np.pi / 2)) & (np.abs(u) < 0.75)
    tooth_l = np.stack([205, 195, 178], -1) * (1 - 0.5 * u ** 2)[..., None] * (1 - 0.3 * gap)[..., None]
    img = np.where(lower[..., None], tooth_l, img)
    img = cv2.GaussianBlur(img, (0, 0), 0.8)
    return np.clip(img, 0, 255).astype(np.uint8)


def load_inmouth(path: str | Path | None = None) -> np.ndarray:
    """An in-mouth image as RGB uint8: `path`, else the generic one (drawn if missing)."""
    if path is None:
        if not GENERIC_INMOUTH.exists():
            return generic_inmouth_image()
        path = GENERIC_INMOUTH
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ShowFaceError("cannot read the in-mouth image", file=path,
                            hint="give a PNG or JPEG photo of the inside of the mouth")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _luma(rgb: np.ndarray) -> np.ndarray:
    return rgb[..., 0] * 0.299 + rgb[..., 1] * 0.587 + rgb[..., 2] * 0.114


def mouth_mask(shape: tuple[int, int], polygon: np.ndarray, feather: float) -> np.ndarray:
    """A soft (0..1 float32) mask of the polygon, its edge blurred by `feather` pixels."""
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(polygon * 16).astype(np.int32)], 255, cv2.LINE_AA, shift=4)
    mask = mask.astype(np.float32) / 255
    if feather > 0:
        mask = cv2.GaussianBlur(mask, (0, 0), feather)
    return mask


def fill_mouth(warped: np.ndarray, target_features: FaceFeatures,
               mouth_image: np.ndarray | None = None, openness: float | None = None,
               match_light: bool | None = None) -> np.ndarray:
    """Paint the open inside of the target's mouth from an in-mouth image.

    mouth_image: the character's own in-mouth photo (RGB, the mouth's inside filling it, teeth at
    the top); None takes the generic one. openness: the inner opening as a fraction of mouth
    width (None: measured from the inner lip lines, or estimated from the outer ones). The image
    is scaled to the opening's width and turned with the mouth, its upper edge on the upper lip,
    so a little opening shows only the upper teeth. match_light (default: only for the generic
    image) scales its brightness to the face's.
    """
    polygon = mouth_interior(target_features, openness)
    out = np.array(warped, copy=True)
    if polygon is None:
        return out
    src = load_inmouth() if mouth_image is None else np.asarray(mouth_image)
    if src.ndim != 3 or src.shape[2] != 3:
        raise ShowFaceError(f"the in-mouth image must be H×W×3 RGB, got shape {src.shape}")
    if match_light is None:
        match_light = mouth_image is None
    half = len(polygon) // 2
    top = polygon[:half]
    left, right = top[0], top[-1]
    width = float(np.linalg.norm(right - left))
    if width < 2:
        return out
    axis = (right - left) / width
    down = np.array([-axis[1], axis[0]])
    top_y = float(((top - left) @ down).min())  # the opening's upper edge, along `down`
    origin = left + top_y * down
    sh, sw = src.shape[:2]
    scale = width / sw
    # in-mouth image -> output image: x along the mouth axis, y down from the upper edge
    M = np.array([[axis[0] * scale, down[0] * scale, origin[0]],
                  [axis[1] * scale, down[1] * scale, origin[1]]], dtype=np.float64)
    h, w = out.shape[:2]
    lo = np.floor(polygon.min(0) - 3).astype(int).clip(0, [w - 1, h - 1])
    hi = np.ceil(polygon.max(0) + 3).astype(int).clip(0, [w - 1, h - 1])
    if np.any(hi <= lo):
        return out
    M[:, 2] -= lo  # work in the mouth's box only
    bw, bh = hi - lo + 1
    inside = cv2.warpAffine(src, M, (int(bw), int(bh)), flags=cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_REPLICATE).astype(np.float32)
    box = out[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1].astype(np.float32)
    if match_light:
        ring = mouth_mask(box.shape[:2], polygon - lo, 0)
        around = cv2.dilate(ring, np.ones((7, 7), np.uint8)) - ring
        if around.sum() > 0:
            skin_rgb = (box * around[..., None]).sum((0, 1)) / around.sum()
            skin = float(_luma(skin_rgb))
            # half-way (in log) to the face's light: teeth stay brighter than skin
            inside *= np.clip(np.sqrt(skin / _GENERIC_SKIN_REFERENCE), 0.5, 1.2)
            # as colourful as the face: a grey photo gets a grey mouth
            chroma = float(np.ptp(skin_rgb) / max(skin, 1.0))
            luma = _luma(inside)[..., None]
            inside = luma + (inside - luma) * np.clip(chroma / _GENERIC_SKIN_CHROMA, 0.0, 1.0)
    alpha = mouth_mask(box.shape[:2], polygon - lo, max(0.6, 0.015 * width))[..., None]
    box = box * (1 - alpha) + inside * alpha
    out[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1] = np.clip(box + 0.5, 0, 255).astype(out.dtype)
    return out


def stretch_mask(map_x: np.ndarray, map_y: np.ndarray, threshold: float = 0.6,
                 feather: float = 3.0) -> np.ndarray:
    """Where the backward map magnifies the base (Jacobian det < threshold): the output shows
    there what the base photo hardly had, a newly appeared area. Soft mask (0..1 float32)."""
    dxdy, dxdx = np.gradient(map_x)
    dydy, dydx = np.gradient(map_y)
    det = dxdx * dydy - dxdy * dydx
    mask = (det < threshold).astype(np.float32)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    return cv2.GaussianBlur(mask, (0, 0), feather) if feather > 0 else mask


def enhance_hidden_side(warped: np.ndarray, map_x: np.ndarray, map_y: np.ndarray,
                        target: FaceFeatures, second_image, second_features: FaceFeatures | None = None,
                        threshold: float = 0.6, grid_step: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Repair the stretched (newly appeared) areas of a primary warp from a second photo.

    warped, map_x, map_y: the primary warp of the base photo to `target` and its backward map.
    The second photo (e.g. the head turned, with the hidden side in view) is warped to the same
    target and used only where the primary warp stretches (§4.5.3, the "enhance" alternative).
    second_image is the photo (with second_features) or a ready FixWarper of it.
    Returns (image, mask used).
    """
    from core.face.warp import FixWarper  # a late import: warp does not need this module

    if isinstance(second_image, FixWarper):
        second_warper = second_image
    else:
        if second_features is None:
            raise ShowFaceError("the second photo needs its features to be warped")
        second_warper = FixWarper(second_image, second_features, grid_step)
    second = second_warper.warp(target)
    mask = stretch_mask(map_x, map_y, threshold)[..., None]
    out = warped.astype(np.float32) * (1 - mask) + second.astype(np.float32) * mask
    return np.clip(out + 0.5, 0, 255).astype(warped.dtype), mask[..., 0]

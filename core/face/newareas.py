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

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures
from core.face.mouth_interior import lip_rims
from core.face.regions import mouth_interior
from core.paths import ASSETS

GENERIC_INMOUTH = ASSETS / "generic" / "inmouth.png"
# mean luminance of the generic image's teeth row, matched to the face's light
_GENERIC_SKIN_REFERENCE = 165.0
_GENERIC_SKIN_CHROMA = 0.35  # (max − min channel) / luma of typical skin
_FILL_FEATHER = 0.035  # the fill's edge blur, per mouth width


def generic_inmouth_image(width: int = 240, height: int = 120, seed: int = 3) -> np.ndarray:
    """A procedural open mouth (RGB uint8): upper teeth, dark cavity, tongue, lower teeth.

    Drawn from scratch (no photo), so it can be shipped with no terms; assets/generic/inmouth.png
    is this function's output. Its colours follow real open mouths (IMM state-6 photos): the
    cavity a dark red-brown (L* about 12, a* about 15), not black; the teeth a short band in
    the upper lip's shadow, dimmer at their tips; the tongue a muted red rising at the bottom.
    """
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    u = (x - width / 2) / (width / 2)  # -1..1 across
    v = y / height                       # 0 top .. 1 bottom
    depth = np.clip(1 - 0.6 * u ** 2, 0, 1)
    # light reaches the corners and the rows under the teeth (the palate's front) a little
    lit = (1 - depth) + 0.35 * np.exp(-((v - 0.3) / 0.12) ** 2)
    cavity = np.array([42.0, 16, 19]) + lit[..., None] * np.array([45.0, 22, 18])
    img = cavity + rng.normal(0, 1.5, cavity.shape)
    # upper teeth: a short band along the top, narrower towards the corners; soft tips
    teeth_low = 0.14 + 0.06 * np.cos(u * np.pi / 2)
    phase = np.arcsin(np.clip(u, -1, 1)) / (np.pi / 2) * 4.5  # ~9 visible teeth
    gap = np.abs(np.sin(np.pi * phase)) ** 8  # 1 between teeth
    shade = (1 - 0.4 * u ** 2 - 0.25 * (v / teeth_low) ** 4) * (1 - 0.2 * np.exp(-v / 0.03))
    tooth = np.array([236.0, 226, 206]) * (shade * (1 - 0.22 * gap))[..., None]
    upper = np.clip((teeth_low - v) * height / 2.0 + 0.5, 0, 1) * (np.abs(u) < 0.92)
    img = img * (1 - upper[..., None]) + tooth * upper[..., None]
    # tongue: a soft, muted red mound rising from the bottom
    tongue = np.exp(-(u / 0.6) ** 2 - ((v - 0.97) / 0.24) ** 2)
    img = img * (1 - 0.75 * tongue[..., None]) + 0.75 * tongue[..., None] * np.array([138, 58, 60])
    # lower teeth: a thin band at the bottom, in the lower lip's shadow
    lower = np.clip((v - (0.93 - 0.03 * np.cos(u * np.pi / 2))) * height / 2.0 + 0.5, 0, 1) \
        * (np.abs(u) < 0.7)
    tooth_l = np.array([190.0, 178, 160]) * ((1 - 0.5 * u ** 2) * (1 - 0.22 * gap))[..., None]
    img = img * (1 - lower[..., None]) + tooth_l * lower[..., None]
    img = cv2.GaussianBlur(img, (0, 0), 0.8)
    return np.clip(img, 0, 255).astype(np.uint8)


_GENERIC_CACHE: dict = {}


def load_inmouth(path: str | Path | None = None) -> np.ndarray:
    """An in-mouth image as RGB uint8: `path`, else the generic one (drawn if missing)."""
    if path is None:
        if not GENERIC_INMOUTH.exists():
            return generic_inmouth_image()
        # read once per file version: a video frame must not pay for a PNG decode
        stamp = GENERIC_INMOUTH.stat().st_mtime_ns
        if _GENERIC_CACHE.get("stamp") != stamp:
            _GENERIC_CACHE.update(stamp=stamp, image=load_inmouth(GENERIC_INMOUTH))
        return _GENERIC_CACHE["image"]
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
               match_light: bool | None = None, gap: "MouthGap | None" = None,
               copy: bool = True) -> np.ndarray:
    """Paint the open inside of the target's mouth from an in-mouth image.

    mouth_image: the character's own in-mouth photo (RGB, the mouth's inside filling it, teeth at
    the top); None takes the generic one. openness: the inner opening as a fraction of mouth
    width (None: measured from the inner lip lines, or estimated from the outer ones). The image
    is scaled to the opening's width and turned with the mouth, its upper edge on the upper lip,
    so a little opening shows only the upper teeth. match_light (default: only for the generic
    image) scales its brightness to the face's.

    gap: the newly appeared band of a mouth the base photo already showed open (from
    split_mouth_map): only that band is painted, from the image's inside below its upper teeth.
    copy=False paints `warped` in place.
    """
    out = np.array(warped, copy=True) if copy else warped
    if gap is not None:
        return _fill_band(out, gap, mouth_image, match_light)
    polygon = mouth_interior(target_features, openness)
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
    # a soft edge: real openings fade into the lips over a few per cent of the mouth's width
    alpha = mouth_mask(box.shape[:2], polygon - lo, max(0.6, _FILL_FEATHER * width))[..., None]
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
    mask = stretch_mask(map_x, map_y, threshold)
    lips = _lips_polygon(target)
    if lips is not None:  # an opening mouth stretches too, but its inside is the in-mouth image's
        mask = mask * (1 - np.minimum(1, 2 * mouth_mask(mask.shape, lips, 2.0)))
    mask = mask[..., None]
    if float(mask.max()) <= 0.01:  # nothing stretched: no second warp (a frame's worth)
        return warped, mask[..., 0]
    second = second_warper.warp(target)
    out = warped.astype(np.float32) * (1 - mask) + second.astype(np.float32) * mask
    return np.clip(out + 0.5, 0, 255).astype(warped.dtype), mask[..., 0]


def _lips_polygon(features: FaceFeatures) -> np.ndarray | None:
    """The outer lip lines as one polygon (upper left to right, lower back), or None."""
    L = features.lines
    if "HighLipTop" not in L or "LowLipBottom" not in L:
        return None
    return np.concatenate([_sorted_line(L["HighLipTop"].points),
                           _sorted_line(L["LowLipBottom"].points)[::-1]])


# --- a base photo whose lips are already apart: split its mouth, do not stretch it ----------
# The mouth's inside between the inner lip lines is not one region. The upper teeth hang from
# the upper jaw and stay under the upper lip; the lower teeth, tongue and lower lip go with the
# jaw. So the warp maps the top `upper` fraction of the base opening rigidly with the upper inner
# lip and the rest with the lower one: a wider target opening leaves a band between them (newly
# appeared: filled from the in-mouth image); a narrower one lets the lips cover the teeth.
MIN_BASE_OPENING = 1.0  # px at the middle: below this the base mouth counts as closed
_SPLIT_DEFAULT = 0.6    # when the opening shows no clear bright (teeth) band
_SEAM_INSET = 0.5       # px: how far inside its marked edge a closed lip's meeting row is taken
# the in-mouth image's rows shown in the band: below its upper teeth (cavity) to above its lower
# teeth (the tongue's top), squeezed into the band, so even a narrow one gets the tongue's hint
_CAVITY_FROM, _CAVITY_TO = 0.27, 0.88
# the band's edges: how far (fraction of its height) and how strongly the light of the teeth
# above and the lip below carries into it, and how much darker it is there (in their shadow)
_EDGE_REACH = 0.35
_EDGE_SHADOW = (0.8, 0.65)
_EDGE_DIM = np.array([0.62, 0.5, 0.5], np.float32)  # a warm shadow: light inside a mouth reddens


@dataclass(frozen=True)
class MouthSplit:
    """The base photo's open mouth: inner lip lines (sorted by x) and the fraction of the opening,
    from the upper inner lip down, that belongs to the upper jaw (its upper teeth)."""

    upper_line: np.ndarray
    lower_line: np.ndarray
    upper: float
    lip_top: np.ndarray | None = None     # HighLipTop, LowLipBottom (sorted), when marked
    lip_bottom: np.ndarray | None = None
    light: float = 1.0  # the lips' light against the generic in-mouth image's (once, at the base)
    # per x (rim_x), how far the photo's dark inside or teeth reach into each lip past its
    # marked inner line (mouth_interior.lip_rims): a closing mouth meets beyond them
    rim_x: np.ndarray | None = None
    rim_upper: np.ndarray | None = None
    rim_lower: np.ndarray | None = None


def _sorted_line(points: np.ndarray) -> np.ndarray:
    return points[np.argsort(points[:, 0], kind="stable")].astype(np.float64)


def mouth_split(image: np.ndarray, features: FaceFeatures) -> MouthSplit | None:
    """The split of an open base mouth, or None (closed, or no inner lip lines).

    The upper fraction ends where the bright band under the upper lip (the upper teeth) does:
    the mean brightness across the middle of the mouth, sampled between the inner lips."""
    L = features.lines
    if "HighLipBottom" not in L or "LowLipTop" not in L:
        return None
    top, bottom = _sorted_line(L["HighLipBottom"].points), _sorted_line(L["LowLipTop"].points)
    lo, hi = max(top[0, 0], bottom[0, 0]), min(top[-1, 0], bottom[-1, 0])
    if hi - lo < 4:
        return None
    x = np.linspace(lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo), 9)
    yt, yb = np.interp(x, top[:, 0], top[:, 1]), np.interp(x, bottom[:, 0], bottom[:, 1])
    if float(np.median(yb - yt)) < MIN_BASE_OPENING:
        return None
    luma = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2GRAY) if image.ndim == 3 \
        else np.asarray(image)
    t = (np.arange(16) + 0.5) / 16
    ys = yt[None, :] + t[:, None] * (yb - yt)[None, :]
    prof = cv2.remap(luma.astype(np.float32), np.broadcast_to(x, ys.shape).astype(np.float32),
                     ys.astype(np.float32), cv2.INTER_LINEAR).mean(axis=1)
    upper = _SPLIT_DEFAULT
    peak = int(np.argmax(prof))
    below = float(prof[peak:].min())
    if float(prof[peak] - below) > 20:
        # the teeth end where the brightness falls half-way from them to what lies below
        half = (float(prof[peak]) + below) / 2
        end = peak + int(np.argmax(prof[peak:] < half))
        f = (prof[end - 1] - half) / max(float(prof[end - 1] - prof[end]), 1e-6)
        upper = float(np.clip(t[end - 1] + f * (t[1] - t[0]), 0.35, 0.85))
    outer = [_sorted_line(L[n].points) if n in L else None for n in ("HighLipTop", "LowLipBottom")]
    polygon = mouth_interior(features)
    light = _light_factor(image, polygon) if polygon is not None and image.ndim == 3 else 1.0
    rims = (None, None, None)
    if outer[0] is not None and outer[1] is not None and image.ndim == 3:
        xs = np.linspace(lo, hi, 32)
        rims = (xs, *lip_rims(image, top, bottom, outer[0], outer[1], xs))
    return MouthSplit(top, bottom, upper, *outer, light, *rims)


def split_mouth_map(split: MouthSplit, target: FaceFeatures, map_x: np.ndarray,
                    map_y: np.ndarray) -> np.ndarray | None:
    """Remap the target's mouth opening in place (map_y, full resolution): its top follows the
    upper inner lip rigidly, its bottom the lower one, each keeping the base's pixel heights.
    Returns the newly appeared band between them (MouthGap), or None where the target opening is no taller than the base's (the lips cover the rest)."""
    L = target.lines
    if "HighLipBottom" not in L or "LowLipTop" not in L:
        return None
    top, bottom = _sorted_line(L["HighLipBottom"].points), _sorted_line(L["LowLipTop"].points)
    lo, hi = max(top[0, 0], bottom[0, 0]), min(top[-1, 0], bottom[-1, 0])
    h, w = map_y.shape
    # the lips too, at full resolution: the coarse grid cannot keep a 3-px lip free of teeth
    lip_t = _sorted_line(L["HighLipTop"].points) if split.lip_top is not None \
        and "HighLipTop" in L else None
    lip_b = _sorted_line(L["LowLipBottom"].points) if split.lip_bottom is not None \
        and "LowLipBottom" in L else None
    ext = [a for a in (top, bottom, lip_t, lip_b) if a is not None]
    x0, x1 = int(np.clip(np.ceil(lo), 0, w)), int(np.clip(np.floor(hi) + 1, 0, w))
    y0 = int(np.clip(np.floor(min(a[:, 1].min() for a in ext)), 0, h))
    y1 = int(np.clip(np.ceil(max(a[:, 1].max() for a in ext)) + 1, 0, h))
    if x1 <= x0 or y1 <= y0:
        return None
    X = np.arange(x0, x1, dtype=np.float64)
    Y = np.arange(y0, y1, dtype=np.float64)[:, None]
    yt = np.interp(X, top[:, 0], top[:, 1])[None, :]
    yb = np.interp(X, bottom[:, 0], bottom[:, 1])[None, :]
    # touching or crossed lips meet at their midline: no row between them, but the lips are
    # still remapped below, so their pixels meet (the coarse grid alone left the teeth showing)
    yt, yb = np.minimum(yt, (yt + yb) / 2), np.maximum(yb, (yt + yb) / 2)
    inside = (Y >= yt) & (Y <= yb)
    sx = map_x[y0:y1, x0:x1].astype(np.float64)
    up, low = split.upper_line, split.lower_line
    ub, lb = np.interp(sx, up[:, 0], up[:, 1]), np.interp(sx, low[:, 0], low[:, 1])
    base_h = np.maximum(lb - ub, 0.0)
    shown = np.minimum(yb - yt, base_h)  # taller than the base: a gap; shorter: lips cover
    upper_end = yt + split.upper * shown
    lower_start = yb - (1 - split.upper) * shown
    sy = np.where(Y <= upper_end, ub + (Y - yt),
                  np.where(Y > lower_start, lb - (yb - Y), ub + split.upper * base_h))
    block = map_y[y0:y1, x0:x1]
    new = np.where(inside, sy, block)
    # closing lips meet with their own colour: the row at a marked inner line is half teeth
    # (or dark), so as the teeth are covered the lips' inner edge is taken up to _SEAM_INSET
    # px further inside each lip (none at the base's opening or wider, all when they touch)
    closing = np.clip(1 - shown / np.maximum(base_h, 1e-6), 0, 1) * (base_h > 0)
    for line, inner, base_outer, base_inner, upper_lip, rim in (
            (lip_t, yt, split.lip_top, ub, True, split.rim_upper),
            (lip_b, yb, split.lip_bottom, lb, False, split.rim_lower)):
        if line is None:
            continue
        yo = np.interp(X, line[:, 0], line[:, 1])[None, :]
        a, b = (yo, inner) if upper_lip else (inner, yo)
        lip = (Y >= a) & (Y <= b) & (b - a > 0.5) & ~inside
        bo = np.interp(sx, base_outer[:, 0], base_outer[:, 1])
        # past the photo's dark (or toothed) lip rim, at least _SEAM_INSET, at most half the lip
        reach = _SEAM_INSET if rim is None else np.maximum(_SEAM_INSET, np.interp(sx, split.rim_x, rim))
        inset = closing * np.minimum(reach, np.abs(base_inner - bo) / 2)
        base_inner = base_inner - inset if upper_lip else base_inner + inset
        ba, bb = (bo, base_inner) if upper_lip else (base_inner, bo)
        f = (Y - a) / np.maximum(b - a, 1e-6)
        new = np.where(lip, ba + f * (bb - ba), new)
    block[...] = new.astype(map_y.dtype)
    # the band's coverage, anti-aliased: a pixel row is a unit interval around Y
    cover = np.clip(np.minimum(Y + 0.5, lower_start) - np.maximum(Y - 0.5, upper_end), 0, 1)
    cover = np.where(inside | (cover > 0), cover, 0.0)
    if float(cover.max()) < 0.05:
        return None
    return MouthGap(x0, y0, cover.astype(np.float32), np.broadcast_to(upper_end, cover.shape),
                    np.broadcast_to(lower_start, cover.shape), float(lo), float(hi - lo),
                    split.light)


@dataclass(frozen=True)
class MouthGap:
    """The newly appeared band of an opening mouth: its mask in the box at (x0, y0) and, per
    pixel, the band's top (the upper teeth's lower edge) in image rows."""

    x0: int
    y0: int
    mask: np.ndarray    # coverage 0..1 (anti-aliased at the band's edges)
    top: np.ndarray
    bottom: np.ndarray  # the lower lip's (or lower teeth's) upper edge
    left: float         # the opening's left end and width (x), for the in-mouth image
    width: float
    light: float        # the generic image's brightness factor for this face (MouthSplit)


def _fill_band(out: np.ndarray, gap: MouthGap, mouth_image: np.ndarray | None,
               match_light: bool | None) -> np.ndarray:
    """Paint the band in place: the in-mouth image's columns across the opening, its rows from
    below its upper teeth (the cavity) to the tongue squeezed into the band's height."""
    src = load_inmouth() if mouth_image is None else np.asarray(mouth_image)
    if src.ndim != 3 or src.shape[2] != 3:
        raise ShowFaceError(f"the in-mouth image must be H×W×3 RGB, got shape {src.shape}")
    if match_light is None:
        match_light = mouth_image is None
    sh, sw = src.shape[:2]
    bh, bw = gap.mask.shape
    scale = sw / max(gap.width, 2.0)
    X = np.arange(gap.x0, gap.x0 + bw, dtype=np.float32)[None, :]
    Y = np.arange(gap.y0, gap.y0 + bh, dtype=np.float32)[:, None]
    map_x = np.broadcast_to((X - gap.left) * scale, (bh, bw)).astype(np.float32)
    depth = np.maximum(gap.bottom - gap.top, 1.0)
    rows = (_CAVITY_TO - _CAVITY_FROM) * sh
    map_y = (_CAVITY_FROM * sh + np.clip((Y - gap.top) / depth, 0, 1) * rows).astype(np.float32)
    inside = cv2.remap(src, map_x, map_y, cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_REPLICATE).astype(np.float32)
    if match_light:
        inside *= gap.light
    box = out[gap.y0:gap.y0 + bh, gap.x0:gap.x0 + bw]
    inside = _shade_band_edges(inside, box, gap, Y)
    alpha = gap.mask[..., None]
    blend = box.astype(np.float32) * (1 - alpha) + inside * alpha
    box[...] = np.clip(blend + 0.5, 0, 255).astype(out.dtype)
    return out


def _shade_band_edges(inside: np.ndarray, box: np.ndarray, gap: MouthGap,
                      Y: np.ndarray) -> np.ndarray:
    """The band's rows next to its edges shaded from what lies just outside it (the upper
    teeth's tips above, the lower lip's inner edge below), in shadow, fading into the cavity:
    a real opening darkens gradually away from the teeth and lips, never a hard-edged black
    crescent. The lips themselves are not touched (the band's mask stays where it was)."""
    bh, bw = gap.mask.shape
    cols = np.arange(bw)
    top, bottom = gap.top[0], gap.bottom[0]
    above = box[np.clip(np.floor(top).astype(int) - gap.y0, 0, bh - 1), cols].astype(np.float32)
    below = box[np.clip(np.ceil(bottom).astype(int) - gap.y0, 0, bh - 1), cols].astype(np.float32)
    depth = np.maximum(bottom - top, 0.0)
    reach = np.clip(_EDGE_REACH * depth, 0.6, 4.0)  # px over which an edge's light fades
    wt = _EDGE_SHADOW[0] * np.exp(-np.maximum(Y - top, 0) / reach)
    wb = _EDGE_SHADOW[1] * np.exp(-np.maximum(bottom - Y, 0) / reach)
    wt, wb = wt[..., None], wb[..., None]
    keep = np.clip(1 - wt - wb, 0, 1)
    return inside * keep + _EDGE_DIM * (wt * above[None] + wb * below[None])


def _light_factor(image: np.ndarray, polygon: np.ndarray) -> float:
    """How much brighter or darker than the generic image's reference the lips around the
    mouth opening are (half-way in log, as fill_mouth does)."""
    h, w = image.shape[:2]
    lo = np.floor(polygon.min(0) - 5).astype(int).clip(0, [w - 1, h - 1])
    hi = np.ceil(polygon.max(0) + 5).astype(int).clip(0, [w - 1, h - 1])
    box = image[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1].astype(np.float32)
    ring = mouth_mask(box.shape[:2], polygon - lo, 0)
    around = cv2.dilate(ring, np.ones((7, 7), np.uint8)) - ring
    if around.sum() <= 0 or box.ndim != 3:
        return 1.0
    skin = float(_luma((box * around[..., None]).sum((0, 1)) / around.sum()))
    return float(np.clip(np.sqrt(skin / _GENERIC_SKIN_REFERENCE), 0.5, 1.2))

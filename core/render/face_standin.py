"""STAND-IN for core.face (FTF application and the FIX warp) while it is not there.

Target features come from the face state by MPEG-4 FAP semantics (jaw opening, lip width and
rounding, lip corners, eyelids, brows, head rotation on a sphere), measured in the face's own
units (ES0 eye separation, MNS0 mouth-nose separation); the warp interpolates the feature
displacements on a coarse grid with precomputed inverse-distance weights and samples the image
once with cv2.remap. core.render.parts uses the real core.face when it is importable.
"""
from __future__ import annotations

import cv2
import numpy as np

from core.face.features import FaceFeatures

# thesis viseme -> (jaw opening, lip width change, lips pressed) in units of the face
VISEME_SHAPES: dict[str, tuple[float, float, float]] = {
    "A": (0.85, -0.05, 0.0), "a": (0.7, 0.10, 0.0), "E": (0.25, 0.30, 0.0),
    "e": (0.45, 0.15, 0.0), "i": (0.30, 0.20, 0.0), "m": (0.0, 0.0, 1.0),
    "n": (0.22, 0.05, 0.0), "o": (0.50, -0.35, 0.0), "u": (0.25, -0.45, 0.0),
    "v": (0.10, 0.05, 0.5), "NULL": (0.0, 0.0, 0.0),
}
LIPS = ("HighLipTop", "HighLipBottom", "LowLipTop", "LowLipBottom")


class FaceFrame:
    """Landmarks of the neutral face the deformations are measured in."""

    def __init__(self, f: FaceFeatures):
        def mean(names):
            pts = [f.lines[n].points for n in names if n in f.lines]
            return np.concatenate(pts).mean(0) if pts else None
        self.right_eye = mean(["RightEyeTop", "RightEyeBottom"])
        self.left_eye = mean(["LeftEyeTop", "LeftEyeBottom"])
        lips = np.concatenate([f.lines[n].points for n in LIPS if n in f.lines])
        self.mouth = lips.mean(0)
        self.mouth_half_width = max(1.0, (lips[:, 0].max() - lips[:, 0].min()) / 2)
        if self.right_eye is None or self.left_eye is None:
            self.es = 2.2 * self.mouth_half_width
        else:
            self.es = float(np.linalg.norm(self.left_eye - self.right_eye))
        head = f.lines.get("Head")
        allp = f.all_points()
        self.center = head.points.mean(0) if head is not None else allp.mean(0)
        self.radius = (float(np.ptp(head.points[:, 0])) / 2 if head is not None
                       else 1.6 * self.es)
        self.radius_y = (float(np.ptp(head.points[:, 1])) / 2 if head is not None
                         else 2.0 * self.es)
        self.neck = self.center + np.array([0.0, 1.2 * self.radius])


def target_features(base: FaceFeatures, frame: FaceFrame, visemes: dict, expressions: dict,
                    head: dict, faps: dict) -> FaceFeatures:
    out = base.copy()
    es = frame.es
    jaw = width = press = 0.0
    for name, w in visemes.items():
        o, wd, p = VISEME_SHAPES.get(name, (0, 0, 0))
        jaw, width, press = jaw + w * o, width + w * wd, press + w * p
    smile = expressions.get("smile", 0.0) - expressions.get("sadness", 0.0)
    surprise = expressions.get("surprise", 0.0)
    fear = expressions.get("fear", 0.0)
    anger = expressions.get("anger", 0.0)
    disgust = expressions.get("disgust", 0.0)
    jaw += 0.5 * surprise + 0.15 * fear
    width += 0.25 * expressions.get("smile", 0.0) + 0.2 * fear
    brow_up = 0.12 * surprise + 0.08 * fear - 0.08 * anger
    for name in LIPS:
        line = out.lines.get(name)
        if line is None:
            continue
        p = line.points
        s = np.clip((p[:, 0] - frame.mouth[0]) / frame.mouth_half_width, -1.2, 1.2)
        mid = np.clip(1 - s * s, 0, 1)
        p[:, 0] += width * 0.18 * frame.mouth_half_width * s
        corner = np.abs(s) ** 2
        p[:, 1] -= smile * 0.10 * es * corner
        if name.startswith("Low"):
            p[:, 1] += jaw * 0.35 * es * (0.35 + 0.65 * mid)
            if name == "LowLipTop":
                p[:, 1] -= press * 0.04 * es * mid
        else:
            p[:, 1] -= jaw * 0.03 * es * mid + disgust * 0.05 * es * mid
            if name == "HighLipBottom":
                p[:, 1] += press * 0.04 * es * mid
    if "Chin" in out.points:
        out.points["Chin"][1] += jaw * 0.35 * es
    hd = out.lines.get("Head")
    if hd is not None:  # the jaw line drops with the jaw, more the lower the point
        below = np.clip((hd.points[:, 1] - frame.mouth[1]) / (0.8 * es), 0, 1)
        hd.points[:, 1] += jaw * 0.35 * es * below
    for side in ("Left", "Right"):
        sgn = 1 if side == "Left" else -1
        blink = (faps.get(19 if side == "Left" else 20, 0.0)) / 1024.0
        top, bottom = out.lines.get(f"{side}EyeTop"), out.lines.get(f"{side}EyeBottom")
        if top is not None and bottom is not None and blink:
            lo = np.interp(top.points[:, 0], *_sorted_xy(bottom.points))
            top.points[:, 1] += np.clip(blink, 0, 1) * (lo - top.points[:, 1]) * 0.9
        for name in (f"{side}BrowTop", f"{side}BrowBottom"):
            brow = out.lines.get(name)
            if brow is not None:
                brow.points[:, 1] -= brow_up * es
                brow.points[:, 0] -= sgn * anger * 0.04 * es
    if smile > 0:
        for name in ("LeftCheek", "RightCheek"):
            if name in out.points:
                out.points[name][1] -= smile * 0.05 * es
    return rotate_head(out, frame, head)


def _sorted_xy(points: np.ndarray):
    order = np.argsort(points[:, 0])
    return points[order, 0], points[order, 1]


def rotate_head(f: FaceFeatures, frame: FaceFrame, head: dict) -> FaceFeatures:
    yaw = np.radians(head.get("yaw", 0.0))
    pitch = np.radians(head.get("pitch", 0.0))
    roll = np.radians(head.get("roll", 0.0))
    if not (yaw or pitch or roll):
        return f
    c, r = frame.center, frame.radius

    def fn(p):
        p = p.copy()
        # a point on a sphere of the head's radius turns by the angle (+yaw = subject's left =
        # image right)
        for axis, ang, rad in ((0, yaw, r), (1, pitch, frame.radius_y)):
            if ang:
                u = np.clip((p[:, axis] - c[axis]) / rad, -0.999, 0.999)
                p[:, axis] = c[axis] + rad * np.sin(np.arcsin(u) + ang)
        if roll:
            d = p - frame.neck
            cs, sn = np.cos(roll), np.sin(roll)
            p = frame.neck + d @ np.array([[cs, sn], [-sn, cs]])
        return p
    return f.transformed(fn)


class CoarseWarper:
    """Inverse-mapping warp: displacements at feature points -> a dense field on a coarse grid
    (precomputed inverse-distance weights) -> cv2.resize -> one cv2.remap."""

    def __init__(self, image: np.ndarray, features: FaceFeatures, frame: FaceFrame, grid: int = 48):
        self.image = image
        h, w = image.shape[:2]
        self.h, self.w = h, w
        feats = features.all_points()
        border = self._border(w, h, 12)
        ring = frame.center + (self._circle(48) * 1.25 * frame.radius * np.array([1.0, 1.25]))
        self.anchors = np.concatenate([feats, border, ring])
        self.n_moving = len(feats)
        gy, gx = np.mgrid[0:grid, 0:grid].astype(np.float64)
        gp = np.stack([gx.ravel() * (w - 1) / (grid - 1), gy.ravel() * (h - 1) / (grid - 1)], 1)
        d2 = ((gp[:, None, :] - self.anchors[None]) ** 2).sum(-1)
        wts = 1.0 / (d2 + (0.02 * frame.es) ** 2) ** 1.5
        self.weights = (wts / wts.sum(1, keepdims=True)).astype(np.float32)
        self.grid = grid
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        self.ident_x, self.ident_y = xs, ys

    @staticmethod
    def _circle(n):
        a = np.linspace(0, 2 * np.pi, n, endpoint=False)
        return np.stack([np.cos(a), np.sin(a)], 1)

    @staticmethod
    def _border(w, h, n):
        t = np.linspace(0, 1, n)
        return np.concatenate([np.stack([t * (w - 1), np.zeros(n)], 1),
                               np.stack([t * (w - 1), np.full(n, h - 1.0)], 1),
                               np.stack([np.zeros(n), t * (h - 1)], 1),
                               np.stack([np.full(n, w - 1.0), t * (h - 1)], 1)])

    def warp(self, base_points: np.ndarray, target_points: np.ndarray) -> np.ndarray:
        # the field at the target position points back to the source (approximately: the weights
        # are those of the base positions, fine for the small moves of a face)
        disp = np.zeros((len(self.anchors), 2), np.float32)
        disp[: self.n_moving] = base_points - target_points
        field = (self.weights @ disp).reshape(self.grid, self.grid, 2)
        fx = cv2.resize(field[..., 0], (self.w, self.h), interpolation=cv2.INTER_LINEAR)
        fy = cv2.resize(field[..., 1], (self.w, self.h), interpolation=cv2.INTER_LINEAR)
        return cv2.remap(self.image, self.ident_x + fx, self.ident_y + fy, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)


def fill_mouth(image: np.ndarray, target: FaceFeatures, in_mouth: np.ndarray | None) -> np.ndarray:
    """Paint the opening between the lips dark (or with the in-mouth image)."""
    top, bottom = target.lines.get("HighLipBottom"), target.lines.get("LowLipTop")
    if top is None or bottom is None:
        return image
    poly = np.concatenate([top.points, bottom.points[::-1]])
    gap = np.interp(bottom.points[:, 0], *_sorted_xy(top.points))
    if float(np.max(bottom.points[:, 1] - gap)) < 1.0:
        return image
    mask = np.zeros(image.shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.round(poly).astype(np.int32)], 255)
    x, y, w, h = cv2.boundingRect(mask)
    if in_mouth is not None and w > 0 and h > 0:
        fill = cv2.resize(in_mouth, (w, h), interpolation=cv2.INTER_AREA)
    else:
        fill = np.full((h, w, 3), (45, 18, 22), np.uint8)
    region = image[y:y + h, x:x + w]
    m = cv2.GaussianBlur(mask[y:y + h, x:x + w], (3, 3), 0)[..., None] / 255.0
    image[y:y + h, x:x + w] = (region * (1 - m) + fill * m).astype(np.uint8)
    return image

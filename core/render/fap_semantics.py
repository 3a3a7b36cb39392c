"""Face states to target features by MPEG-4 FAP semantics, for what an FTF library lacks.

Jaw opening, lip width and rounding, lips pressed (visemes); lip corners, brows, cheeks
(expressions); eyelids (FAPs 19/20, the idle blink); head rotation on a sphere of the head's
size (yaw, pitch) and a tilt about the neck (roll). Amounts are in the face's own unit, the eye
separation (MPEG-4's ES0), so they fit any face. The demo builder makes its "derived" FTFs with
these where no model photo shows a state (core.character.demo_ftf); the face model uses them
directly for blinks, roll and any state the character's library does not have.
"""
from __future__ import annotations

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
            top.points[:, 1] += np.clip(blink, 0, 1) * (lo - top.points[:, 1])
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

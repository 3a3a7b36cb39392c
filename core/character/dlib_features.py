"""dlib's 68 landmarks -> the thesis's feature lines (Table 4-2), for the demo character.

Used by build_demo when core.face.detect is not importable. dlib gives the jaw, brows (one
line each), eyes, nose and both lip contours; what it lacks is estimated from face proportions
and said so here: the top of the head (an ellipse above the brows), the lower brow lines (the
upper ones moved down by a brow's thickness), forehead points and cheek centres.
"""
from __future__ import annotations

import numpy as np

from core.errors import ShowFaceError
from core.face.features import LINE_SEGMENTS, FaceFeatures, FeatureLine


def _line(points: np.ndarray, segments: int, per_segment: int = 4) -> FeatureLine:
    """Resample the polyline evenly by arc length into `segments` equal segments."""
    d = np.r_[0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    n = segments * per_segment + 1
    s = np.linspace(0, d[-1], n)
    pts = np.stack([np.interp(s, d, points[:, 0]), np.interp(s, d, points[:, 1])], 1)
    return FeatureLine(pts, list(range(0, n, per_segment)))


def detect_landmarks(image: np.ndarray) -> np.ndarray:
    import dlib  # noqa: PLC0415 - optional dependency ([detect])
    import face_recognition_models  # noqa: PLC0415

    detector = dlib.get_frontal_face_detector()
    predictor = dlib.shape_predictor(face_recognition_models.pose_predictor_model_location())
    image = np.ascontiguousarray(image, dtype=np.uint8)  # dlib silently finds nothing otherwise
    faces = detector(image, 1) or detector(image, 2)
    if not faces:
        raise ShowFaceError("no face found in the photo", hint="use a frontal, well-lit photo")
    face = max(faces, key=lambda r: r.width() * r.height())
    shape = predictor(image, face)
    return np.array([[shape.part(i).x, shape.part(i).y] for i in range(68)], np.float64)


def features_from_landmarks(p: np.ndarray, size: tuple[int, int]) -> FaceFeatures:
    seg = LINE_SEGMENTS
    es = float(np.linalg.norm(p[42:48].mean(0) - p[36:42].mean(0)))
    lines: dict[str, FeatureLine] = {}
    lines["RightBrowTop"] = _line(p[17:22], seg["RightBrowTop"])
    lines["LeftBrowTop"] = _line(p[22:27], seg["LeftBrowTop"])
    down = np.array([0.0, 0.12 * es])  # a brow's thickness
    lines["RightBrowBottom"] = _line(p[17:22] + down, seg["RightBrowBottom"])
    lines["LeftBrowBottom"] = _line(p[22:27] + down, seg["LeftBrowBottom"])
    lines["RightEyeTop"] = _line(p[[36, 37, 38, 39]], 2)
    lines["RightEyeBottom"] = _line(p[[36, 41, 40, 39]], 2)
    lines["LeftEyeTop"] = _line(p[[42, 43, 44, 45]], 2)
    lines["LeftEyeBottom"] = _line(p[[42, 47, 46, 45]], 2)
    lines["Nose"] = _line(p[[31, 32, 33, 34, 35]], seg["Nose"])
    lines["HighLipTop"] = _line(p[48:55], 3)
    lines["HighLipBottom"] = _line(p[[48, 61, 62, 63, 54]], 3)
    lines["LowLipTop"] = _line(p[[48, 67, 66, 65, 54]], 3)
    lines["LowLipBottom"] = _line(p[[48, 59, 58, 57, 56, 55, 54]], 3)
    # Head, clockwise from the top: an ellipse over the brows, then the jaw from image right
    # to image left.
    jaw = p[0:17]
    cx, top_y = (jaw[0, 0] + jaw[16, 0]) / 2, p[17:27, 1].min() - 1.1 * es
    rx, y0 = (jaw[16, 0] - jaw[0, 0]) / 2, (jaw[0, 1] + jaw[16, 1]) / 2
    a = np.linspace(-np.pi / 2, 0, 9)
    right_arc = np.stack([cx + rx * np.cos(a), y0 + (y0 - top_y) * np.sin(a)], 1)
    left_arc = np.stack([cx - rx * np.cos(a[::-1]), y0 + (y0 - top_y) * np.sin(a[::-1])], 1)
    head = np.concatenate([right_arc, jaw[::-1][1:-1], left_arc])
    lines["Head"] = _line(head, seg["Head"], 8)
    points = {
        "Chin": p[8],
        "LeftCheek": 0.5 * (p[14] + p[35]) + np.array([0.0, -0.1 * es]),
        "RightCheek": 0.5 * (p[2] + p[31]) + np.array([0.0, -0.1 * es]),
        "LeftForehead": p[26] + np.array([0.0, -0.75 * es]),
        "RightForehead": p[17] + np.array([0.0, -0.75 * es]),
    }
    return FaceFeatures(lines, points, None, size)

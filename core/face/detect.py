"""Automatic first guess of the features: dlib's face detector and 68-point shape predictor
(iBUG 300-W layout), mapped to our named lines. The user corrects the guess in the studio.

Optional: `pip install showface[detect]` brings `dlib-bin` and `face-recognition-models` (the
predictor file ships inside that package; nothing is downloaded at run time). Licences: dlib is
under the Boost Software License; face_recognition_models' package metadata says MIT and its
LICENSE file is CC0 1.0, and dlib-models' README, where the 68-point model comes from, says the
model was trained on iBUG 300-W, whose licence excludes commercial use — so the 68-point model
must not be used in a commercial product.

Mapping (iBUG indices): eyes 36-41 / 42-47 (a midpoint added between the two upper and the two
lower points, so every eye line has a middle point like IMM's), brows 17-21 / 22-26 (the upper
edge: BrowTop), outer lips 48-59, inner lips 60-67, jaw 0-16 (the lower Head, clockwise), the
nose from the bridge 27-30 and the nostril base 31-35 (its sides offset from the bridge line by
IMM-like proportions of the inter-ocular distance). The rest is estimated by
`core.face.segments.complete` (brow bottoms, the top of the head, the hair line, FDP points);
ears are left for the user.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine
from core.face.segments import complete

INSTALL_HINT = "pip install showface[detect]"
MODEL_FILE = "shape_predictor_68_face_landmarks.dat"


@functools.lru_cache(maxsize=1)
def _models():
    try:
        import dlib  # noqa: PLC0415 - optional dependency
    except ImportError:
        raise ShowFaceError("automatic feature detection needs dlib, which is not installed",
                            hint=INSTALL_HINT) from None
    try:
        from importlib.resources import files  # noqa: PLC0415
        path = files("face_recognition_models") / "models" / MODEL_FILE
    except ModuleNotFoundError:
        raise ShowFaceError("automatic feature detection needs face_recognition_models "
                            "(the 68-point model), which is not installed", hint=INSTALL_HINT) from None
    if not Path(str(path)).is_file():
        raise ShowFaceError(f"the 68-point model {MODEL_FILE} is missing from "
                            "face_recognition_models", hint=f"reinstall it: {INSTALL_HINT}")
    return dlib.get_frontal_face_detector(), dlib.shape_predictor(str(path))


def available() -> bool:
    try:
        _models()
        return True
    except ShowFaceError:
        return False


def _as_rgb(image) -> np.ndarray:
    if isinstance(image, (str, Path)):
        import cv2  # noqa: PLC0415
        bgr = cv2.imread(str(image), cv2.IMREAD_COLOR) if Path(image).is_file() else None
        if bgr is None:
            raise ShowFaceError("cannot read the photo (missing, or not an image)", file=image)
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    arr = np.asarray(image)
    if arr.ndim == 2:
        arr = np.repeat(arr[..., None], 3, axis=2)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4):
        raise ShowFaceError(f"expected an RGB photo, got an array of shape {arr.shape}")
    arr = arr[..., :3]
    if arr.dtype != np.uint8:
        arr = np.clip(arr * (255.0 if arr.max() <= 1.0 else 1.0), 0, 255).astype(np.uint8)
    return np.ascontiguousarray(arr)


def detect_landmarks(image, upsample: int = 1, source: str | Path | None = None) -> np.ndarray:
    """The 68 iBUG landmarks (x, y) of the largest face in an RGB photo (array or path);
    `source` names the photo in errors when `image` is an array read from it."""
    rgb = _as_rgb(image)
    source = image if isinstance(image, (str, Path)) else source
    detector, predictor = _models()
    faces = detector(rgb, upsample)
    if not faces:
        raise ShowFaceError("no face found in the photo", file=source,
                            hint="use a frontal, well-lit photo, or mark the features by hand")
    face = max(faces, key=lambda r: r.width() * r.height())
    shape = predictor(rgb, face)
    return np.array([[shape.part(i).x, shape.part(i).y] for i in range(68)], dtype=np.float64)


def _with_mid(p: np.ndarray, idx: list[int]) -> np.ndarray:
    """Points idx (4 of them) with the midpoint of the two middle ones inserted: 5 points."""
    q = p[idx]
    return np.vstack([q[:2], (q[1] + q[2]) / 2, q[2:]])


def features_from_landmarks(p: np.ndarray, size: tuple[int, int] | None = None,
                            image: str | None = None, estimate: bool = True) -> FaceFeatures:
    """Our lines from the 68 landmarks (see the module doc); estimate=True adds the rest."""
    p = np.asarray(p, dtype=np.float64).reshape(68, 2)
    eye_r, eye_l = p[36:42].mean(axis=0), p[42:48].mean(axis=0)
    iod = float(np.linalg.norm(eye_l - eye_r))
    right = (eye_l - eye_r) / max(iod, 1e-9)          # image-left to image-right along the eyes
    down = np.array([-right[1], right[0]])
    side = lambda pt, k, d=0.0: pt + iod * (k * right + d * down)  # noqa: E731
    nose = np.vstack([side(p[27], -0.13), side(p[29], -0.14), side(p[31], -0.06, -0.2),
                      p[31:36], side(p[35], 0.06, -0.2), side(p[29], 0.14), side(p[27], 0.13)])
    lines = {
        "RightEyeTop": FeatureLine(_with_mid(p, [36, 37, 38, 39]), [0, 2, 4]),
        "RightEyeBottom": FeatureLine(_with_mid(p, [36, 41, 40, 39]), [0, 2, 4]),
        "LeftEyeTop": FeatureLine(_with_mid(p, [42, 43, 44, 45]), [0, 2, 4]),
        "LeftEyeBottom": FeatureLine(_with_mid(p, [42, 47, 46, 45]), [0, 2, 4]),
        "RightBrowTop": FeatureLine(p[17:22], [0, 2, 4]),
        "LeftBrowTop": FeatureLine(p[22:27], [0, 2, 4]),
        "HighLipTop": FeatureLine(p[48:55], [0, 2, 4, 6]),
        "LowLipBottom": FeatureLine(p[[48, 59, 58, 57, 56, 55, 54]], [0, 2, 4, 6]),
        "HighLipBottom": FeatureLine(p[60:65], [0, 1, 3, 4]),
        "LowLipTop": FeatureLine(p[[60, 67, 66, 65, 64]], [0, 1, 3, 4]),
        "Nose": FeatureLine(nose, [0, 2, 5, 8, 10]),
        "Head": FeatureLine(p[16::-1], [0, 8, 16]),
    }
    f = FaceFeatures(lines, {"Chin": p[8].copy()}, image=image, size=size)
    return complete(f) if estimate else f


def detect_features(image, *, progress=None, cancelled=None, upsample: int = 1,
                    estimate: bool = True) -> FaceFeatures:
    """The automatic first guess for a photo (RGB array or path). progress(fraction) and
    cancelled() -> bool are the studio's task hooks; a cancelled run raises ShowFaceError."""
    def step(x: float) -> None:
        if cancelled is not None and cancelled():
            raise ShowFaceError("feature detection cancelled")
        if progress is not None:
            progress(x)
    step(0.0)
    rgb = _as_rgb(image)
    step(0.2)
    landmarks = detect_landmarks(rgb, upsample,
                                 source=image if isinstance(image, (str, Path)) else None)
    step(0.8)
    name = Path(image).name if isinstance(image, (str, Path)) else None
    out = features_from_landmarks(landmarks, (rgb.shape[1], rgb.shape[0]), name, estimate)
    step(1.0)
    return out

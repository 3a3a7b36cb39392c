"""Measuring faces in video frames: dlib's 68-point landmarks (the same predictor as the
character's first-guess features) and the mouth opening they give, so real and animated frames
are measured the same way.

The face box is found once per clip (the median of the detections on a few frames: a GRID talker
hardly moves) and the landmarks are fitted in it on every frame, which is fast (~2 ms a frame).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.face.align import interocular
from core.face.features import FaceFeatures

INNER_TOP, INNER_BOTTOM = (61, 62, 63), (67, 66, 65)  # dlib's inner lip, upper and lower


def read_frames(path: str | Path) -> tuple[list[np.ndarray], float]:
    """Every video frame as a contiguous RGB array (dlib needs contiguous memory), and the fps."""
    import av  # noqa: PLC0415 - PyAV bundles FFmpeg
    path = Path(path)
    if not path.is_file():
        raise ShowFaceError("video file not found", file=path)
    try:
        with av.open(str(path)) as c:
            stream = c.streams.video[0]
            fps = float(stream.average_rate or 25)
            frames = [np.ascontiguousarray(f.to_ndarray(format="rgb24")) for f in c.decode(stream)]
    except (av.error.FFmpegError, IndexError) as exc:
        raise ShowFaceError(f"cannot decode the video: {exc}", file=path) from None
    if not frames:
        raise ShowFaceError("the video has no frames", file=path)
    return frames, fps


class Landmarker:
    def __init__(self):
        try:
            import dlib  # noqa: PLC0415 - optional ([detect])
            import face_recognition_models  # noqa: PLC0415
        except ImportError:
            raise ShowFaceError("measuring mouths in video needs dlib",
                                hint="pip install 'showface[detect]'") from None
        self._dlib = dlib
        self.detector = dlib.get_frontal_face_detector()
        self.predictor = dlib.shape_predictor(face_recognition_models.pose_predictor_model_location())

    def face_box(self, frames: list[np.ndarray], tries: int = 8):
        """The median face box over up to `tries` frames spread through the clip."""
        boxes = []
        for i in np.linspace(0, len(frames) - 1, min(tries, len(frames))).astype(int):
            for up in (0, 1):
                found = self.detector(frames[i], up)
                if found:
                    r = max(found, key=lambda b: b.width() * b.height())
                    boxes.append((r.left(), r.top(), r.right(), r.bottom()))
                    break
        if not boxes:
            raise ShowFaceError("no face found in the video frames",
                                hint="a frontal, well-lit talking head is needed")
        x0, y0, x1, y1 = np.median(np.array(boxes), axis=0).round().astype(int)
        return self._dlib.rectangle(int(x0), int(y0), int(x1), int(y1))

    def landmarks(self, frame: np.ndarray, box) -> np.ndarray:
        s = self.predictor(np.ascontiguousarray(frame), box)
        return np.array([[s.part(i).x, s.part(i).y] for i in range(68)], np.float64)

    def track(self, frames: list[np.ndarray], box=None) -> np.ndarray:
        """(n_frames, 68, 2) landmarks."""
        box = box or self.face_box(frames)
        return np.stack([self.landmarks(f, box) for f in frames])


def opening_from_landmarks(lm: np.ndarray) -> np.ndarray:
    """Inner-lip gap in inter-ocular distances, per frame, from (n, 68, 2) landmarks."""
    lm = np.asarray(lm)
    gap = np.linalg.norm(lm[:, INNER_BOTTOM] - lm[:, INNER_TOP], axis=2).mean(axis=1)
    iod = np.linalg.norm(lm[:, 42:48].mean(axis=1) - lm[:, 36:42].mean(axis=1), axis=1)
    return gap / np.maximum(iod, 1e-9)


def opening_from_features(f: FaceFeatures) -> float:
    """Inner-lip gap at the mouth's middle in inter-ocular distances, from feature lines."""
    from core.render.face_model import mouth_opening  # the render area's own measure
    return mouth_opening(f) / interocular(f)


def detect_features(image: np.ndarray, landmarker: Landmarker | None = None) -> FaceFeatures:
    """The photo's features from the face detector: core.face.detect when it is there, else the
    dlib 68 landmarks mapped to the thesis's lines (core.character.dlib_features)."""
    try:
        from core.face.detect import detect_features as detect  # noqa: PLC0415
    except ImportError:
        detect = None
    image = np.ascontiguousarray(image)
    if detect is not None:
        return detect(image)
    from core.character.dlib_features import features_from_landmarks  # noqa: PLC0415
    lm = landmarker or Landmarker()
    h, w = image.shape[:2]
    return features_from_landmarks(lm.landmarks(image, lm.face_box([image])), (w, h))

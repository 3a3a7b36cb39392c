"""`FaceFeatures`: the named feature lines and points of one photo (thesis Table 4-2).

Coordinates are image pixels, x right, y down. "Left" is the subject's left (the image's right
in a frontal photo). Eyes, brows and lips run from the subject's right to left (image left to
right); Head runs clockwise from the top. Lines a photo does not show may be absent.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core.atomic import write_text_atomic
from core.errors import ShowFaceError
from core.jsonfile import read_json

FORMAT = "showface.features/1"

# Table 4-2: line name -> number of segments.
LINE_SEGMENTS: dict[str, int] = {
    "Head": 4, "Hair": 2,
    "LeftBrowTop": 2, "LeftBrowBottom": 2, "LeftEyeTop": 2, "LeftEyeBottom": 2,
    "RightBrowTop": 2, "RightBrowBottom": 2, "RightEyeTop": 2, "RightEyeBottom": 2,
    "Nose": 4,
    "HighLipTop": 3, "HighLipBottom": 3, "LowLipTop": 3, "LowLipBottom": 3,
    "LeftEar": 1, "RightEar": 1,
}
LINE_NAMES: tuple[str, ...] = tuple(LINE_SEGMENTS)
# Table 4-2 points with their MPEG-4 FDP.
POINT_FDPS: dict[str, str] = {
    "LeftForehead": "11.2", "RightForehead": "11.3",
    "LeftCheek": "5.1", "RightCheek": "5.2", "Chin": "2.10",
}
POINT_NAMES: tuple[str, ...] = tuple(POINT_FDPS)


@dataclass
class FeatureLine:
    """An ordered polyline; `control` indexes the points that split it into segments."""

    points: np.ndarray  # (N, 2) float64
    control: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=np.float64).reshape(-1, 2)
        self.control = [int(c) for c in self.control]

    def segments(self) -> list[np.ndarray]:
        """The points of each segment (neighbouring segments share their control point)."""
        cuts = self.control or [0, len(self.points) - 1]
        return [self.points[a:b + 1] for a, b in zip(cuts[:-1], cuts[1:])]

    def copy(self) -> "FeatureLine":
        return FeatureLine(self.points.copy(), list(self.control))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, FeatureLine) and self.control == other.control
                and self.points.shape == other.points.shape
                and bool(np.allclose(self.points, other.points)))


@dataclass
class FaceFeatures:
    """Feature lines and points of one image (the thesis's FaceFeature structure)."""

    lines: dict[str, FeatureLine] = field(default_factory=dict)
    points: dict[str, np.ndarray] = field(default_factory=dict)
    image: str | None = None
    size: tuple[int, int] | None = None  # (width, height)

    def __post_init__(self) -> None:
        self.points = {k: np.asarray(v, dtype=np.float64).reshape(2) for k, v in self.points.items()}

    # --- access -------------------------------------------------------------------------
    def all_points(self) -> np.ndarray:
        """Every line point then every named point, in a fixed order (LINE_NAMES, POINT_NAMES)."""
        parts = [self.lines[n].points for n in LINE_NAMES if n in self.lines]
        parts += [self.points[n][None] for n in POINT_NAMES if n in self.points]
        return np.concatenate(parts) if parts else np.zeros((0, 2))

    def copy(self) -> "FaceFeatures":
        return FaceFeatures({k: v.copy() for k, v in self.lines.items()},
                            {k: v.copy() for k, v in self.points.items()}, self.image, self.size)

    def transformed(self, fn) -> "FaceFeatures":
        """A copy with every coordinate array passed through fn((N,2)) -> (N,2)."""
        out = self.copy()
        for line in out.lines.values():
            line.points = np.asarray(fn(line.points), dtype=np.float64)
        for k, p in out.points.items():
            out.points[k] = np.asarray(fn(p[None]), dtype=np.float64)[0]
        return out

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, FaceFeatures) and self.lines == other.lines
                and self.points.keys() == other.points.keys()
                and all(np.allclose(self.points[k], other.points[k]) for k in self.points)
                and self.image == other.image and tuple(self.size or ()) == tuple(other.size or ()))

    # --- JSON ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "format": FORMAT,
            "image": self.image,
            "size": list(self.size) if self.size else None,
            "lines": {n: {"points": [[round(float(x), 3), round(float(y), 3)] for x, y in l.points],
                          "control": list(l.control)}
                      for n, l in self.lines.items()},
            "points": {n: [round(float(p[0]), 3), round(float(p[1]), 3)]
                       for n, p in self.points.items()},
        }

    @classmethod
    def from_dict(cls, data: dict, source: str | Path | None = None) -> "FaceFeatures":
        def bad(msg: str) -> ShowFaceError:
            return ShowFaceError(msg, file=source,
                                 hint="fix the file or re-mark the features in the studio")
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise bad(f"not a features file: expected \"format\": \"{FORMAT}\"")
        lines: dict[str, FeatureLine] = {}
        for name, entry in (data.get("lines") or {}).items():
            if name not in LINE_SEGMENTS:
                raise bad(f"unknown feature line {name!r}; known: {', '.join(LINE_NAMES)}")
            try:
                pts = np.asarray(entry["points"], dtype=np.float64)
                control = [int(c) for c in entry.get("control", [])]
            except (KeyError, TypeError, ValueError) as exc:
                raise bad(f"line {name!r}: points must be a list of [x, y] pairs ({exc})") from None
            if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
                raise bad(f"line {name!r}: needs at least two [x, y] points")
            if not np.all(np.isfinite(pts)):
                raise bad(f"line {name!r}: a coordinate is not a finite number")
            if any(c < 0 or c >= len(pts) for c in control) or control != sorted(control):
                raise bad(f"line {name!r}: control indices must be increasing and inside 0..{len(pts) - 1}")
            lines[name] = FeatureLine(pts, control)
        points: dict[str, np.ndarray] = {}
        for name, p in (data.get("points") or {}).items():
            if name not in POINT_FDPS:
                raise bad(f"unknown feature point {name!r}; known: {', '.join(POINT_NAMES)}")
            try:
                arr = np.asarray(p, dtype=np.float64).reshape(2)
            except (TypeError, ValueError):
                raise bad(f"point {name!r}: must be [x, y]") from None
            points[name] = arr
        size = data.get("size")
        return cls(lines, points, data.get("image"), tuple(size) if size else None)

    def save(self, path: str | Path) -> None:
        write_text_atomic(path, json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: str | Path) -> "FaceFeatures":
        path = Path(path)
        return cls.from_dict(read_json(path, "features file"), source=path)

"""The IMM face database's ASF landmark files (AAM-API shape files) as `FaceFeatures`.

58 points: jaw 0-12 (image left -> right), subject's left eye 13-20, right eye 21-28, left brow
29-33, right brow 34-38, outer lip 39-46, nose 47-57 (see ../shared/data/README.md).

Mapping to our lines: the eye paths split at their corners into EyeTop / EyeBottom; the brow
paths run along the brows' upper edge, so they are BrowTop; the outer lip splits at its corners
into HighLipTop / LowLipBottom; the nose path is Nose as it is (left bridge, nostrils, right
bridge); the jaw is the lower part of Head (clockwise: image right end, chin, image left end).
IMM has no inner lip, brow bottom, top of head, hair line or ears. With `estimate=True` those
(but not the ears) are estimated by `core.face.segments.complete`: the inner lips meet 45% of the
way down between the outer lips (parting for an open mouth), the brow bottom is the top moved
down by a tapering brow thickness, the crown closes the jaw with an ellipse.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine
from core.face.segments import complete

N_POINTS = 58
# our line -> IMM point indices, ordered image left to right (Head: clockwise from image right)
IMM_LINES: dict[str, list[int]] = {
    "Head": list(range(12, -1, -1)),
    "LeftEyeTop": [17, 16, 15, 14, 13],
    "LeftEyeBottom": [17, 18, 19, 20, 13],
    "RightEyeTop": [21, 22, 23, 24, 25],
    "RightEyeBottom": [21, 28, 27, 26, 25],
    "LeftBrowTop": [29, 30, 31, 32, 33],
    "RightBrowTop": [38, 37, 36, 35, 34],
    "HighLipTop": [39, 40, 41, 42, 43],
    "LowLipBottom": [39, 46, 45, 44, 43],
    "Nose": list(range(47, 58)),
}
# Control points by landmark meaning (not geometry), so that every IMM photo splits its lines at
# the same landmarks and the piecewise-proportional correspondence between two IMM feature sets is
# point k <-> point k: eye and brow middles, the cupid's bow peaks (40, 42) and the points below
# them (46, 44), the nose wings (49, 55) and its lowest middle point (52), the chin (6).
IMM_CONTROLS: dict[str, list[int]] = {
    "Head": [0, 6, 12], "Nose": [0, 2, 5, 8, 10],
    "HighLipTop": [0, 1, 3, 4], "LowLipBottom": [0, 1, 3, 4],
    **{f"{s}{p}": [0, 2, 4] for s in ("Left", "Right") for p in ("EyeTop", "EyeBottom", "BrowTop")},
}
# The lines that carry annotated points only (what evaluations compare).
ANNOTATED_LINES: tuple[str, ...] = tuple(IMM_LINES)
LIP_LINES: tuple[str, ...] = ("HighLipTop", "LowLipBottom")

_NAME = re.compile(r"^(\d+)-(\d)([mf])$")


def read_asf_points(path: str | Path) -> tuple[np.ndarray, str | None]:
    """The 58 relative (x, y) points of an ASF file and its host image name."""
    path = Path(path)
    try:
        text = path.read_text(encoding="latin-1")
    except FileNotFoundError:
        raise ShowFaceError("ASF landmark file not found", file=path) from None
    except OSError as exc:
        raise ShowFaceError(f"cannot read ASF file: {exc.strerror}", file=path) from None
    rows: list[tuple[int, list[str]]] = [(i + 1, ln.split()) for i, ln in enumerate(text.splitlines())
                                         if ln.strip() and not ln.lstrip().startswith("#")]
    if not rows:
        raise ShowFaceError("empty ASF file", file=path)
    try:
        count = int(rows[0][1][0])
    except ValueError:
        raise ShowFaceError("expected the number of points", file=path, line=rows[0][0]) from None
    if count != N_POINTS:
        raise ShowFaceError(f"expected {N_POINTS} points (IMM layout), found {count}",
                            file=path, line=rows[0][0])
    if len(rows) < 1 + count:
        raise ShowFaceError(f"only {len(rows) - 1} of {count} point rows", file=path)
    pts = np.empty((count, 2))
    for k, (lineno, cols) in enumerate(rows[1:1 + count]):
        try:
            pts[k] = float(cols[2]), float(cols[3])
        except (IndexError, ValueError):
            raise ShowFaceError("a point row must be <path> <type> <x> <y> <index> <from> <to>",
                                file=path, line=lineno) from None
    host = rows[1 + count][1][0] if len(rows) > 1 + count else None
    return pts, host


def load_asf(path: str | Path, size: tuple[int, int] = (640, 480),
             estimate: bool = False) -> FaceFeatures:
    """Features (image pixels) from an IMM ASF file; `size` = the photo's (width, height)."""
    rel, host = read_asf_points(path)
    pts = rel * np.asarray(size, dtype=np.float64)
    f = FaceFeatures({name: FeatureLine(pts[idx], IMM_CONTROLS[name])
                      for name, idx in IMM_LINES.items()}, image=host, size=tuple(size))
    f.points["Chin"] = pts[6].copy()
    return complete(f) if estimate else f


def imm_path(imm_dir: str | Path, subject: int, state: int) -> Path:
    """The ASF file of a subject (1-40) in a state (1-6): NN-Kg.asf, whatever the gender letter."""
    imm_dir = Path(imm_dir)
    for g in ("m", "f"):
        p = imm_dir / f"{subject:02d}-{state}{g}.asf"
        if p.exists():
            return p
    raise ShowFaceError(f"no ASF file for subject {subject:02d} in state {state}", file=imm_dir,
                        hint="the IMM files are named NN-Kg.asf")


def subjects(imm_dir: str | Path) -> list[int]:
    """The subject numbers that have an ASF file."""
    found = {int(m.group(1)) for p in Path(imm_dir).glob("*.asf") if (m := _NAME.match(p.stem))}
    return sorted(found)


def load_subject(imm_dir: str | Path, subject: int, state: int,
                 estimate: bool = False) -> FaceFeatures:
    return load_asf(imm_path(imm_dir, subject, state), estimate=estimate)

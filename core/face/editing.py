"""Editing a photo's features: pure hit-testing over plain pointer events, and undoable commands.

The studio's canvas items only translate Qt events into `PointerEvent`s and these calls, then
draw; every change is one of the commands below pushed on the undo stack (STYLE.md). A drag
changes nothing while it lasts: on release the studio pushes one `MovePoint` with the position
the drag started from and where it ended.

A feature is addressed by a `PointRef`: a vertex of a named line (`index` set) or a named point
(FDP, `index` None). Commands call `notify(name)` after each do/undo so views can redraw the
one feature that changed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from core.commands import Command
from core.face.features import POINT_NAMES, FaceFeatures, FeatureLine

Notify = Callable[[str], None] | None


@dataclass(frozen=True)
class PointerEvent:
    """A mouse event in image coordinates, free of any GUI toolkit."""

    x: float
    y: float
    button: str = "left"                      # left | right | middle
    modifiers: frozenset[str] = field(default_factory=frozenset)  # shift, ctrl, alt


@dataclass(frozen=True)
class PointRef:
    name: str              # a line name or a point name
    index: int | None = None  # vertex index for a line; None for a named point

    @property
    def is_named_point(self) -> bool:
        return self.index is None


# --- hit-testing -------------------------------------------------------------------------

def nearest_point(features: FaceFeatures, x: float, y: float, radius: float,
                  only: str | None = None) -> PointRef | None:
    """The vertex or named point closest to (x, y) within `radius`, or None.

    `only` restricts the search to one line (or one named point); the selected line wins
    over others when vertices of two lines coincide.
    """
    best, best_d = None, radius
    for name, line in features.lines.items():
        if only is not None and name != only:
            continue
        if len(line.points) == 0:
            continue
        d = np.hypot(line.points[:, 0] - x, line.points[:, 1] - y)
        i = int(np.argmin(d))
        if d[i] <= best_d:
            best, best_d = PointRef(name, i), float(d[i])
    for name, p in features.points.items():
        if only is not None and name != only:
            continue
        d = float(np.hypot(p[0] - x, p[1] - y))
        if d <= best_d:
            best, best_d = PointRef(name), d
    return best


def nearest_segment(points: np.ndarray, x: float, y: float, radius: float) -> tuple[int, np.ndarray] | None:
    """Where a click at (x, y) falls on a polyline: (insert index, foot of the perpendicular).

    The insert index is the position the new vertex takes (between vertex i-1 and i).
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2:
        return None
    a, b = pts[:-1], pts[1:]
    ab = b - a
    length2 = np.maximum((ab ** 2).sum(axis=1), 1e-12)
    t = np.clip(((np.array([x, y]) - a) * ab).sum(axis=1) / length2, 0.0, 1.0)
    foot = a + t[:, None] * ab
    d = np.hypot(foot[:, 0] - x, foot[:, 1] - y)
    i = int(np.argmin(d))
    if d[i] > radius:
        return None
    return i + 1, foot[i]


def click_action(features: FaceFeatures, selected: str | None, event: PointerEvent,
                 radius: float) -> tuple[str, object]:
    """Decide what a click does, without doing it.

    Returns one of ("drag", PointRef), ("delete", PointRef), ("insert", (line, index, xy)),
    ("append", (line, xy)), ("place", (point_name, xy)) or ("none", None).
    Right-click or ctrl-click on a vertex deletes it; a click near a vertex of the selected
    feature drags it (shift: of any feature, which then becomes the selected one); on a segment
    of the selected line inserts; elsewhere it extends the selected line (or places the
    selected named point).
    """
    any_feature = selected is None or "shift" in event.modifiers  # shift grabs any feature
    hit = nearest_point(features, event.x, event.y, radius, only=None if any_feature else selected)
    deleting = event.button == "right" or "ctrl" in event.modifiers
    if hit is not None:
        return ("delete", hit) if deleting else ("drag", hit)
    if selected is None or deleting:
        return ("none", None)
    xy = np.array([event.x, event.y], dtype=np.float64)
    if selected in POINT_NAMES:
        return ("place", (selected, xy))
    line = features.lines.get(selected)
    if line is not None:
        seg = nearest_segment(line.points, event.x, event.y, radius)
        if seg is not None:
            return ("insert", (selected, seg[0], seg[1]))
    return ("append", (selected, xy))


# --- commands ----------------------------------------------------------------------------

class _FeatureCommand(Command):
    def __init__(self, features: FaceFeatures, notify: Notify = None):
        self.features = features
        self.notify = notify

    def _changed(self, name: str) -> None:
        if self.notify is not None:
            self.notify(name)


def _get(features: FaceFeatures, ref: PointRef) -> np.ndarray:
    if ref.is_named_point:
        return features.points[ref.name].copy()
    return features.lines[ref.name].points[ref.index].copy()


def _set(features: FaceFeatures, ref: PointRef, xy: np.ndarray) -> None:
    if ref.is_named_point:
        features.points[ref.name] = np.asarray(xy, dtype=np.float64).copy()
    else:
        features.lines[ref.name].points[ref.index] = xy


class MovePoint(_FeatureCommand):
    """Move one vertex or named point.

    With `merge=True` (keyboard nudges, or a drag pushed while it moves) successive moves of
    the same point merge into one command; a drag pushed once on release leaves it False so
    two drags stay two undo steps.
    """

    def __init__(self, features: FaceFeatures, ref: PointRef, new_xy, old_xy=None,
                 notify: Notify = None, merge: bool = False):
        super().__init__(features, notify)
        self.ref = ref
        self.merge = merge
        self.new = np.asarray(new_xy, dtype=np.float64).reshape(2).copy()
        self.old = (_get(features, ref) if old_xy is None
                    else np.asarray(old_xy, dtype=np.float64).reshape(2).copy())
        self.label = f"move {ref.name} point"

    def do(self) -> None:
        _set(self.features, self.ref, self.new)
        self._changed(self.ref.name)

    def undo(self) -> None:
        _set(self.features, self.ref, self.old)
        self._changed(self.ref.name)

    def merge_with(self, other: Command) -> bool:
        if (isinstance(other, MovePoint) and self.merge and other.merge
                and other.features is self.features and other.ref == self.ref):
            self.new = other.new.copy()
            return True
        return False


class PlacePoint(_FeatureCommand):
    """Set a named point (FDP) that may not exist yet; undo removes it again if it was absent."""

    def __init__(self, features: FaceFeatures, name: str, xy, notify: Notify = None):
        super().__init__(features, notify)
        self.name = name
        self.new = np.asarray(xy, dtype=np.float64).reshape(2).copy()
        self.old = features.points.get(name)
        self.old = None if self.old is None else self.old.copy()
        self.label = f"place {name}"

    def do(self) -> None:
        self.features.points[self.name] = self.new.copy()
        self._changed(self.name)

    def undo(self) -> None:
        if self.old is None:
            self.features.points.pop(self.name, None)
        else:
            self.features.points[self.name] = self.old.copy()
        self._changed(self.name)


class InsertPoint(_FeatureCommand):
    """Insert a vertex into a line at `index` (len = append); creates the line if absent."""

    def __init__(self, features: FaceFeatures, line: str, index: int | None, xy,
                 notify: Notify = None):
        super().__init__(features, notify)
        self.line = line
        existing = features.lines.get(line)
        n = 0 if existing is None else len(existing.points)
        self.index = n if index is None else max(0, min(int(index), n))
        self.xy = np.asarray(xy, dtype=np.float64).reshape(2).copy()
        self.created = existing is None
        self.label = f"add point to {line}"

    def do(self) -> None:
        if self.created:
            self.features.lines[self.line] = FeatureLine(np.zeros((0, 2)), [])
        fl = self.features.lines[self.line]
        fl.points = np.insert(fl.points, self.index, self.xy, axis=0)
        fl.control = [c + 1 if c >= self.index else c for c in fl.control]
        self._changed(self.line)

    def undo(self) -> None:
        fl = self.features.lines[self.line]
        fl.points = np.delete(fl.points, self.index, axis=0)
        fl.control = [c - 1 if c > self.index else c for c in fl.control]
        if self.created:
            del self.features.lines[self.line]
        self._changed(self.line)


class DeletePoint(_FeatureCommand):
    """Delete a vertex (the line goes when its last vertex does) or a named point."""

    def __init__(self, features: FaceFeatures, ref: PointRef, notify: Notify = None):
        super().__init__(features, notify)
        self.ref = ref
        self.before_line = None if ref.is_named_point else features.lines[ref.name].copy()
        self.before_point = features.points[ref.name].copy() if ref.is_named_point else None
        self.label = f"delete {ref.name} point"

    def do(self) -> None:
        if self.ref.is_named_point:
            self.features.points.pop(self.ref.name, None)
        else:
            fl = self.features.lines[self.ref.name]
            i = self.ref.index
            fl.points = np.delete(fl.points, i, axis=0)
            fl.control = [c - 1 if c > i else c for c in fl.control if c != i]
            if len(fl.points) == 0:
                del self.features.lines[self.ref.name]
        self._changed(self.ref.name)

    def undo(self) -> None:
        if self.ref.is_named_point:
            self.features.points[self.ref.name] = self.before_point.copy()
        else:
            self.features.lines[self.ref.name] = self.before_line.copy()
        self._changed(self.ref.name)


class ReplaceLines(_FeatureCommand):
    """Replace whole lines and named points at once: smooth, snap, mirror, automatic guess.

    `lines` / `points` map a name to its new value, or to None to remove it.
    """

    def __init__(self, features: FaceFeatures, lines: dict[str, FeatureLine | None] | None = None,
                 points: dict[str, np.ndarray | None] | None = None, label: str = "replace lines",
                 notify: Notify = None):
        super().__init__(features, notify)
        self.new_lines = {k: (None if v is None else v.copy()) for k, v in (lines or {}).items()}
        self.new_points = {k: (None if v is None else np.asarray(v, dtype=np.float64).copy())
                           for k, v in (points or {}).items()}
        self.old_lines = {k: (features.lines[k].copy() if k in features.lines else None)
                          for k in self.new_lines}
        self.old_points = {k: (features.points[k].copy() if k in features.points else None)
                           for k in self.new_points}
        self.label = label

    def _apply(self, lines: dict, points: dict) -> None:
        for name, line in lines.items():
            if line is None:
                self.features.lines.pop(name, None)
            else:
                self.features.lines[name] = line.copy()
            self._changed(name)
        for name, p in points.items():
            if p is None:
                self.features.points.pop(name, None)
            else:
                self.features.points[name] = p.copy()
            self._changed(name)

    def do(self) -> None:
        self._apply(self.new_lines, self.new_points)

    def undo(self) -> None:
        self._apply(self.old_lines, self.old_points)

    @property
    def is_empty(self) -> bool:
        return not self.new_lines and not self.new_points


# --- long edits, run on a worker -------------------------------------------------------------

def snap_lines(features: FaceFeatures, names: list[str], image: np.ndarray, *,
               progress: Callable[[float], None] = lambda f: None,
               cancelled: Callable[[], bool] = lambda: False) -> dict[str, FeatureLine] | None:
    """Each named line snapped to the photo's edges (core.face.marking.snap_line), keeping off
    the other lines as they were; None if cancelled. `features` is a copy the caller gives up:
    the result goes into one ReplaceLines command on the GUI thread."""
    from core.face.marking import snap_line  # noqa: PLC0415 - skimage loads only when snapping

    out: dict[str, FeatureLine] = {}
    for k, name in enumerate(names):
        if cancelled():
            return None
        out[name] = snap_line(name, features.lines[name], image, features)
        progress((k + 1) / len(names))
    return out

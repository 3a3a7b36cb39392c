"""Where things go in the timeline scene: time <-> x, and the rows (ruler, groups, tracks, lanes)."""
from __future__ import annotations

from dataclasses import dataclass, field

from core.authoring.layout import MAIN, TRACKS, Layout

HEADER_W = 160.0
RULER_H = 34.0
GROUP_ROW = 15.0
TRACK_H = {"speech": 74.0, "expression": 28.0, "head": 28.0, "fap": 28.0}
TRACK_TITLES = {"speech": "Speech", "expression": "Expression", "head": "Head", "fap": "FAP"}
LANE_SUB = 13.0          # a branch lane stacks its tracks in sub-rows this high
LANE_PAD = 6.0
VISEME_H = 14.0          # the viseme strip at the bottom of the speech track


@dataclass
class Row:
    key: str             # track name, or "lane:<branch path>"
    title: str
    top: float
    height: float
    lane: str = MAIN
    track: str | None = None


@dataclass
class Geometry:
    px_per_ms: float = 0.15
    rows: list[Row] = field(default_factory=list)
    group_top: float = RULER_H
    group_depth: int = 0
    height: float = 0.0

    def x(self, t_ms: float) -> float:
        return HEADER_W + t_ms * self.px_per_ms

    def t(self, x: float) -> float:
        return max(0.0, (x - HEADER_W) / self.px_per_ms)

    def arrange(self, lay: Layout) -> None:
        self.group_depth = max([g.depth for g in lay.groups if g.lane == MAIN] + [-1]) + 1
        y = RULER_H + GROUP_ROW * self.group_depth + 4
        self.rows = []
        for track in TRACKS:
            self.rows.append(Row(track, TRACK_TITLES[track], y, TRACK_H[track], MAIN, track))
            y += TRACK_H[track]
        for lane in lay.lanes:
            h = LANE_SUB * len(TRACKS) + 2 * LANE_PAD
            self.rows.append(Row("lane:" + lane.key, lane.label, y, h, lane.key))
            y += h
        self.height = y + 8

    def row_at(self, y: float) -> Row | None:
        return next((r for r in self.rows if r.top <= y < r.top + r.height), None)

    def block_rect(self, lane: str, track: str) -> tuple[float, float]:
        """(top, height) of a block of `track` on `lane`."""
        if lane == MAIN:
            row = next(r for r in self.rows if r.key == track)
            h = row.height - (VISEME_H + 6 if track == "speech" else 6)
            return row.top + 3, h
        row = next(r for r in self.rows if r.lane == lane)
        k = TRACKS.index(track)
        return row.top + LANE_PAD + k * LANE_SUB, LANE_SUB - 1

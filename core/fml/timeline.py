"""The resolved timeline and the face state at any instant (a pure function of time).

A move is a linear transition (thesis §3.1): the face goes to the move's target and back. The
envelope rises over an attack and falls over a release of min(300 ms, a third of the move) each,
with a smoothstep shape so that neither the value nor its rate of change jumps. Expressions of
one type take the strongest active move; `normal` fades the others out; head angles and FAP
values of parallel moves add up, head angles within the model's <range>s. Visemes are left empty: the render splitter fills them from the
speech track of the active talks.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from core.fml.state import FaceState, TalkSpan

RAMP_MS = 300.0


@dataclass
class ResolvedMove:
    kind: str                 # talk, expr, hdmv, fap, nop
    type: str | None          # expr: smile..; hdmv: yaw/pitch/roll; fap: "3".."68"; else None
    val: float | None
    text: str | None
    start_ms: float
    end_ms: float
    act: int                  # 0-based act index
    path: str                 # e.g. /fml/story/act[1]/par/talk
    node: object = field(default=None, compare=False, repr=False)   # the model node it came from

    def to_json(self) -> dict:
        return {"kind": self.kind, "type": self.type, "val": _num(self.val), "text": self.text,
                "start_ms": _num(self.start_ms), "end_ms": _num(self.end_ms), "act": self.act,
                "path": self.path}


def _num(x: float | None):
    if x is None:
        return None
    x = round(float(x), 3)
    return int(x) if x == int(x) else x


def envelope(t: np.ndarray | float, start, end):
    """0..1: smoothstep up over the attack, 1 while held, smoothstep down over the release."""
    t, start, end = np.asarray(t, float), np.asarray(start, float), np.asarray(end, float)
    length = end - start
    ramp = np.minimum(RAMP_MS, length / 3.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(ramp > 0, (t - start) / ramp, 1.0)
        fall = np.where(ramp > 0, (end - t) / ramp, 1.0)
    x = np.clip(np.minimum(rise, fall), 0.0, 1.0)
    inside = (t >= start) & (t <= end) & (length > 0)
    return np.where(inside, x * x * (3.0 - 2.0 * x), 0.0)


@dataclass
class Timeline:
    moves: list[ResolvedMove]
    duration_ms: float
    pending: dict | None = None        # {"event": name, "at_ms": W} when an excl waits
    fps: float = 25.0
    # the model's <range> elements as (low, high) degrees per head axis; angles are clamped
    head_limits: dict[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.moves.sort(key=lambda mv: mv.start_ms)   # stable: document order among equals
        self._starts = np.array([mv.start_ms for mv in self.moves], float)
        self._ends = np.array([mv.end_ms for mv in self.moves], float)

    def to_json(self) -> dict:
        return {"fps": _num(self.fps), "duration_ms": _num(self.duration_ms),
                "pending": ({"event": self.pending["event"], "at_ms": _num(self.pending["at_ms"])}
                            if self.pending else None),
                "moves": [mv.to_json() for mv in self.moves]}

    def dumps(self) -> str:
        return json.dumps(self.to_json(), indent=1)

    def active(self, t_ms: float) -> list[ResolvedMove]:
        hits = np.nonzero((self._starts <= t_ms) & (self._ends >= t_ms))[0]
        return [self.moves[i] for i in hits]

    @property
    def waiting_from(self) -> float | None:
        return float(self.pending["at_ms"]) if self.pending else None

    def state(self, t_ms: float) -> FaceState:
        expressions: dict[str, float] = {}
        head: dict[str, float] = {}
        faps: dict[int, float] = {}
        talks: list[TalkSpan] = []
        neutral = 0.0
        for mv in self.active(t_ms):
            if mv.kind == "talk":
                if mv.start_ms <= t_ms < mv.end_ms:
                    talks.append(TalkSpan(mv.text or "", mv.start_ms, mv.end_ms, mv.path))
                continue
            if mv.kind == "nop":
                continue
            amount = float(envelope(t_ms, mv.start_ms, mv.end_ms))
            if mv.kind == "expr":
                weight = amount * (mv.val if mv.val is not None else 100.0) / 100.0
                if mv.type == "normal":
                    neutral = max(neutral, weight)
                else:
                    expressions[mv.type] = max(expressions.get(mv.type, 0.0), weight)
            elif mv.kind == "hdmv":
                head[mv.type] = head.get(mv.type, 0.0) + amount * mv.val
            elif mv.kind == "fap" and int(mv.type) > 2:
                faps[int(mv.type)] = faps.get(int(mv.type), 0.0) + amount * mv.val
        for axis, (low, high) in self.head_limits.items():
            if axis in head:
                head[axis] = min(max(head[axis], low), high)
        if neutral:
            expressions = {k: w * (1.0 - neutral) for k, w in expressions.items()}
        expressions = {k: w for k, w in expressions.items() if w > 0}
        waiting = self.pending is not None and t_ms >= self.pending["at_ms"]
        return FaceState(t_ms=float(t_ms), expressions=expressions, head=head, faps=faps,
                         talks=tuple(talks), waiting=waiting)

    def frame_times(self, fps: float | None = None) -> np.ndarray:
        """The instants of the frames that start before the timeline ends (at least one), at
        `fps` (default its own) — the same count as the speech track's."""
        fps = fps or self.fps
        count = max(1, int(np.ceil(self.duration_ms * fps / 1000.0 - 1e-6)))
        return np.arange(count) * 1000.0 / fps

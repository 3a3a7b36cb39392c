"""FML to MPEG-4 face animation parameters and back (thesis §3.6, ../shared/MPEG4.md).

Per frame: visemes of the active talk -> FAP 1, expressions -> FAP 2 (the two strongest),
head yaw/pitch/roll -> FAPs 49/48/50 in angle units (AU = 1e-5 rad), `fap` moves -> themselves.
Visemes come from a VisemeTiming provider (speech's, or the letter estimate): inside a viseme
FAP 1 shows it alone (blend 63); within BLEND_MS of a boundary it mixes with the neighbour,
reaching an even mix (32) on the boundary, so the mouth moves without cuts. The mask is the
same on every frame: the FAPs the story uses.
"""
from __future__ import annotations

import math

from core.fml.fap_file import FapFrame, FapSequence
from core.fml.state import FaceState
from core.fml.talk_timing import EstimatedVisemes, VisemeTiming
from core.fml.timeline import Timeline, envelope
from core.fml.values import EXPRESSIONS
from core.speech.visemes import MPEG4_TO_THESIS

HEAD_FAPS = {"pitch": 48, "yaw": 49, "roll": 50}
FAP_HEAD = {n: axis for axis, n in HEAD_FAPS.items()}
AU_PER_DEGREE = math.radians(1.0) / 1e-5
FAP2_EXPRESSION = {n: name for name, n in EXPRESSIONS.items()}
BLEND_MS = 60.0


def _viseme_fap(segments: list[tuple[int, float, float]], t: float) -> tuple[int, int, int, int]:
    """FAP 1 at `t` ms into a talk from its (viseme, start, end) segments."""
    for i, (vis, start, end) in enumerate(segments):
        if start <= t < end or i == len(segments) - 1:
            half = max((end - start) / 2.0, 1e-6)
            h = min(BLEND_MS, half)
            to_start, to_end = t - start, end - t
            if to_start < to_end and i > 0:
                other, dist = segments[i - 1][0], to_start
            elif to_end <= to_start and i + 1 < len(segments):
                other, dist = segments[i + 1][0], to_end
            else:
                return (vis, 0, 63, 0)
            blend = 32 + round(31 * min(1.0, max(dist, 0.0) / h))
            return (vis, other, blend, 0)
    return (0, 0, 63, 0)


def timeline_to_faps(timeline: Timeline, fps: float | None = None,
                     visemes: VisemeTiming | None = None, name: str = "showface") -> FapSequence:
    fps = float(fps or timeline.fps)
    provider = visemes or EstimatedVisemes()
    kinds = {mv.kind for mv in timeline.moves}
    low = sorted({int(mv.type) for mv in timeline.moves if mv.kind == "fap"})
    mask: set[int] = set(low)
    if "talk" in kinds:
        mask.add(1)
    if "expr" in kinds:
        mask.add(2)
    if "hdmv" in kinds:
        mask.update(HEAD_FAPS.values())
    tracks: dict[int, list[tuple[int, float, float]]] = {}
    seq = FapSequence(name, fps)
    for index, t in enumerate(timeline.frame_times(fps)):
        state = timeline.state(float(t))
        values: dict[int, object] = {}
        if 1 in mask:
            values[1] = (0, 0, 63, 0)
            for mv in timeline.active(float(t)):
                if mv.kind == "talk" and mv.start_ms <= t < mv.end_ms:
                    key = id(mv)
                    if key not in tracks:
                        tracks[key] = provider.visemes(mv.text or "", mv.end_ms - mv.start_ms, mv.node)
                    values[1] = _viseme_fap(tracks[key], float(t) - mv.start_ms)
                    break
        if 2 in mask:
            top = sorted(state.expressions.items(), key=lambda kv: -kv[1])[:2] + [("normal", 0.0)] * 2
            (e1, a1), (e2, a2) = top[0], top[1]
            values[2] = (EXPRESSIONS[e1], round(63 * a1), EXPRESSIONS[e2], round(63 * a2), 0, 0)
        for axis, number in HEAD_FAPS.items():
            if number in mask:
                values[number] = round(state.head.get(axis, 0.0) * AU_PER_DEGREE)
        for number in low:
            if number > 2:
                values[number] = round(state.faps.get(number, 0.0))
        _direct_fap_1_2(timeline, float(t), values)
        seq.frames.append(FapFrame(index, values))
    return seq


def _direct_fap_1_2(timeline: Timeline, t: float, values: dict) -> None:
    """`<fap type="1|2" val=N>` selects viseme / expression N directly while it is active."""
    for mv in timeline.active(t):
        if mv.kind == "fap" and mv.type in ("1", "2"):
            amount = float(envelope(t, mv.start_ms, mv.end_ms))
            if amount <= 0:
                continue
            if mv.type == "1":
                values[1] = (int(mv.val), 0, 63, 0)
            else:
                values[2] = (int(mv.val), round(63 * amount), 0, 0, 0, 0)


def faps_to_states(seq: FapSequence) -> list[FaceState]:
    """The reverse mapping on import: one FaceState per frame (visemes in the thesis's set)."""
    states = []
    for frame in seq.frames:
        visemes: dict[str, float] = {}
        expressions: dict[str, float] = {}
        head: dict[str, float] = {}
        faps: dict[int, float] = {}
        for number, value in frame.values.items():
            if number == 1:
                v1, v2, blend = value[0], value[1], value[2]
                w1 = min(max(blend, 0), 63) / 63.0
                for vis, w in ((v1, w1), (v2, 1.0 - w1)):
                    name = MPEG4_TO_THESIS.get(vis, "NULL")
                    if w > 0:
                        visemes[name] = visemes.get(name, 0.0) + w
            elif number == 2:
                for select, intensity in ((value[0], value[1]), (value[2], value[3])):
                    name = FAP2_EXPRESSION.get(select)
                    if name and name != "normal" and intensity > 0:
                        expressions[name] = max(expressions.get(name, 0.0), intensity / 63.0)
            elif number in FAP_HEAD:
                head[FAP_HEAD[number]] = value / AU_PER_DEGREE
            else:
                faps[number] = float(value)
        states.append(FaceState(t_ms=frame.frame * 1000.0 / seq.fps, visemes=visemes,
                                expressions=expressions, head=head, faps=faps))
    return states

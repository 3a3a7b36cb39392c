"""Rendered face states -> an MPEG-4 `.fap` file through core.fml's writer (fap_file).

Unlike `showface fap` (core.fml.mpeg4, from the timeline), the visemes here are the ones the
player showed, from the speech track, so the file matches the video frame for frame. The mask
is the same on every frame: the FAPs any frame uses.
"""
from __future__ import annotations

from core.fml.fap_file import FapFrame, FapSequence, write
from core.fml.mpeg4 import AU_PER_DEGREE, HEAD_FAPS
from core.fml.values import EXPRESSIONS
from core.speech.visemes import THESIS_TO_MPEG4


def _fap1(visemes: dict) -> tuple[int, int, int, int]:
    top = sorted(((w, v) for v, w in visemes.items() if w > 0 and v != "NULL"), reverse=True)
    if not top:
        return (0, 0, 63, 0)
    v1 = THESIS_TO_MPEG4.get(top[0][1], 0)
    if len(top) == 1:
        return (v1, 0, 63, 0)
    v2 = THESIS_TO_MPEG4.get(top[1][1], 0)
    return (v1, v2, int(round(63 * top[0][0] / (top[0][0] + top[1][0]))), 0)


def states_to_faps(states, fps: float, name: str = "showface") -> FapSequence:
    mask: set[int] = set()
    for st in states:
        if st.talks or st.visemes:
            mask.add(1)
        if st.expressions:
            mask.add(2)
        mask.update(HEAD_FAPS[a] for a, v in st.head.items() if v and a in HEAD_FAPS)
        mask.update(int(k) for k in st.faps if int(k) > 2)
    seq = FapSequence(name, float(fps))
    for i, st in enumerate(states):
        values: dict[int, object] = {}
        if 1 in mask:
            values[1] = _fap1(st.visemes)
        if 2 in mask:
            top = sorted(st.expressions.items(), key=lambda kv: -kv[1])[:2] + [("normal", 0.0)] * 2
            (e1, a1), (e2, a2) = top[0], top[1]
            values[2] = (EXPRESSIONS[e1], round(63 * min(1.0, a1)), EXPRESSIONS[e2],
                         round(63 * min(1.0, a2)), 0, 0)
        for axis, number in HEAD_FAPS.items():
            if number in mask:
                values[number] = round(st.head.get(axis, 0.0) * AU_PER_DEGREE)
        for number in sorted(n for n in mask if n > 2 and n not in HEAD_FAPS.values()):
            values[number] = round(st.faps.get(number, 0.0))
        seq.frames.append(FapFrame(i, values))
    return seq


def write_states(path, states, fps: float, name: str = "showface") -> None:
    write(states_to_faps(states, fps, name), path)

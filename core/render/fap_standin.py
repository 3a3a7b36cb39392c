"""STAND-IN .fap writer (MPEG-4 FAP text file) from face states, used while core.fml has none.

FAP 1 viseme (the two strongest, blend 0-63), FAP 2 expression (intensity 0-63), FAPs 19/20
eyelids as given, 48-50 head pitch, yaw, roll in AU (1e-5 rad).
"""
from __future__ import annotations

import math

from core.atomic import write_text_atomic
from core.speech.visemes import THESIS_TO_MPEG4

EXPRESSIONS = {"normal": 0, "smile": 1, "sadness": 2, "anger": 3, "fear": 4, "disgust": 5,
               "surprise": 6}


def write_fap_standin(path, states, fps: int, name: str = "showface") -> None:
    lines = ["# ShowFace .fap export", f"2.1 {name} {fps} {len(states)}"]
    for i, st in enumerate(states):
        values: dict[int, list[int]] = {}
        vis = sorted(((w, v) for v, w in st.visemes.items() if w > 0), reverse=True)
        if vis:
            v1 = THESIS_TO_MPEG4.get(vis[0][1], 0)
            v2 = THESIS_TO_MPEG4.get(vis[1][1], 0) if len(vis) > 1 else v1
            total = sum(w for w, _ in vis[:2])
            values[1] = [v1, v2, int(round(63 * vis[0][0] / total)), 0]
        ex = sorted(((a, e) for e, a in st.expressions.items() if a > 0), reverse=True)
        if ex:
            e1, a1 = EXPRESSIONS.get(ex[0][1], 0), int(round(63 * min(1, ex[0][0])))
            e2, a2 = (EXPRESSIONS.get(ex[1][1], 0), int(round(63 * min(1, ex[1][0])))) if len(ex) > 1 else (0, 0)
            values[2] = [e1, a1, e2, a2, 0, 0]
        for fap, v in st.faps.items():
            values[int(fap)] = [int(round(v))]
        for fap, axis in ((48, "pitch"), (49, "yaw"), (50, "roll")):
            if st.head.get(axis):
                values[fap] = [int(round(math.radians(st.head[axis]) * 1e5))]
        mask = ["1" if k in values else "0" for k in range(1, 69)]
        lines.append(" ".join(mask))
        lines.append(" ".join([str(i)] + [str(x) for k in sorted(values) for x in values[k]]))
    write_text_atomic(path, "\n".join(lines) + "\n")

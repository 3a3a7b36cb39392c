"""State tags of model photos: what a photo shows, so FTFs can be learned between states.

`neutral`, `viseme:NAME`, `expr:NAME` (smile, anger, surprise, sadness, fear, disgust, ...),
`head:AXIS±DEG` (yaw, pitch, roll; yaw+ turns towards the subject's left).
"""
from __future__ import annotations

import re

from core.errors import ShowFaceError

EXPRESSIONS = ("smile", "anger", "surprise", "sadness", "fear", "disgust")
SUGGESTED_STATES: tuple[str, ...] = (
    ("neutral",) + tuple(f"expr:{e}" for e in EXPRESSIONS)
    + ("head:yaw+30", "head:yaw-30", "head:pitch+20", "head:pitch-20", "head:roll+20")
    + tuple(f"viseme:{v}" for v in ("a", "e", "i", "o", "u", "m", "f", "th", "s", "l", "r"))
)
_STATE = re.compile(r"^(neutral|viseme:[\w-]+|expr:[\w-]+|head:(yaw|pitch|roll)[+-]\d+(\.\d+)?)$")

# IMM face database: the digit before the gender letter in NN-Kg.jpg.
IMM_STATES = {"1": "neutral", "2": "expr:smile", "3": "head:yaw-30", "4": "head:yaw+30",
              "5": "neutral", "6": "expr:free"}


def check_state(tag: str, source: str | None = None) -> str:
    tag = tag.strip()
    if not _STATE.match(tag):
        raise ShowFaceError(f"unknown photo state {tag!r}", file=source,
                            hint="use neutral, viseme:NAME, expr:NAME or head:yaw+30 (pitch, roll)")
    return tag


def ftf_name(src: str, dst: str) -> str:
    """The library name of an FTF: the destination state when learned from neutral."""
    return dst if src == "neutral" else f"{src}->{dst}"


def imm_state(filename: str) -> str:
    """The state an IMM photo shows, from its name (`01-2m.jpg` -> expr:smile)."""
    m = re.match(r"^\d+-(\d)[mf]", filename)
    return IMM_STATES.get(m.group(1), "neutral") if m else "neutral"

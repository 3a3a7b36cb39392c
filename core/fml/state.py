"""`FaceState`: what the face does at one instant — the contract between the timeline and the
video kernel. A frame is a pure function of (FaceState, character, size)."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class TalkSpan:
    """A talk move in progress: its text and where in it we are (the splitter turns this into
    visemes from the speech track)."""

    text: str
    start_ms: float
    end_ms: float
    path: str = ""  # the move's path in the document, e.g. /fml/story/act[1]/par/talk


@dataclass(frozen=True)
class FaceState:
    t_ms: float
    # thesis viseme name (Table 4-1: A a E e i m n o u v NULL) -> weight 0..1; filled by the
    # render splitter from the speech track of the active talk.
    visemes: dict[str, float] = field(default_factory=dict)
    # FML expr type (smile, anger, surprise, sadness, fear, disgust) -> amount 0..1
    expressions: dict[str, float] = field(default_factory=dict)
    # head rotation in degrees: yaw (turn, + = subject's left), pitch (nod, + = down), roll (tilt)
    head: dict[str, float] = field(default_factory=dict)
    # low-level MPEG-4 FAP number (3..68) -> value in FAP units
    faps: dict[int, float] = field(default_factory=dict)
    talks: tuple[TalkSpan, ...] = ()
    # True while the story waits on an excl event: the player idles (blinks, slight motion)
    waiting: bool = False

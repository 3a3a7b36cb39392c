"""The splitter: a resolved timeline -> a face state for every frame, with the visemes of the
talk in progress filled from the speech track, and the sound placed on the same clock.

A story stopped at an `excl` with no event yet has `pending`; from its time on the face idles
(core.render.idle) for as long as the player waits.
"""
from __future__ import annotations

import dataclasses

from core.fml.state import FaceState
from core.render import parts
from core.render.audio_kernel import TrackAudioKernel
from core.render.clock import frame_time_ms, plain_fps
from core.render.idle import idle_motion
from core.render.speech_track import SpeechTrack, UtteranceCache
from core.speech.blocks import frame_count_ms, frame_rate


def frame_count(duration_ms: float, fps) -> int:
    """Frames that start before the story ends (core.speech.blocks' count); at least one."""
    return max(1, frame_count_ms(duration_ms, fps))


class StorySplitter:
    """`rate` is the exact frame rate (a Fraction: 30000/1001 at 29.97); `fps` the same as a
    plain number (int when whole)."""

    def __init__(self, timeline, track: SpeechTrack, fps):
        self.timeline = timeline
        self.track = track
        self.rate = frame_rate(fps)
        self.fps = plain_fps(self.rate)
        self.duration_ms = float(timeline.duration_ms)
        self.frame_count = frame_count(self.duration_ms, self.rate)
        self.pending = getattr(timeline, "pending", None)

    def time_of(self, index: int) -> float:
        return frame_time_ms(index, self.rate)

    def state(self, t_ms: float) -> FaceState:
        st = self.timeline.state(t_ms)
        visemes = self.track.visemes_at(t_ms)
        if st.waiting:
            head, faps = idle_motion(t_ms)
            head = {k: st.head.get(k, 0.0) + v for k, v in head.items()}
            return dataclasses.replace(st, visemes=visemes, head={**st.head, **head},
                                       faps={**st.faps, **faps})
        return dataclasses.replace(st, visemes=visemes)

    def frame_state(self, index: int) -> FaceState:
        return self.state(self.time_of(index))


@dataclasses.dataclass
class Program:
    """Everything resolved for one story and set of events: what the mixer plays."""

    timeline: object
    splitter: StorySplitter
    track: SpeechTrack
    audio: TrackAudioKernel

    @property
    def frame_count(self) -> int:
        return self.splitter.frame_count


def build_program(doc, utterances: UtteranceCache, *, fps=None, events=None,
                  length_ms: float | None = None) -> Program:
    """Resolve the document with the voice's talk timing and the events, and speak it.
    fps: a number or Fraction (29.97 is NTSC's 30000/1001); default the story's, else 25."""
    rate = frame_rate(fps) if fps is not None else None
    timeline = parts.resolve_timeline(doc, events=events, timing=utterances, fps=rate)
    rate = rate or frame_rate(getattr(timeline, "fps", None) or 25)
    track = SpeechTrack(timeline, utterances, rate, length_ms=length_ms)
    splitter = StorySplitter(timeline, track, rate)
    return Program(timeline, splitter, track,
                   TrackAudioKernel(track.audio, track.sample_rate, rate))

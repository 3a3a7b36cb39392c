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
from core.render.idle import idle_motion
from core.render.speech_track import SpeechTrack, UtteranceCache
from core.speech.blocks import frame_count_ms


def frame_count(duration_ms: float, fps: int) -> int:
    """Frames that start before the story ends (core.speech.blocks' count); at least one."""
    return max(1, frame_count_ms(duration_ms, fps))


class StorySplitter:
    def __init__(self, timeline, track: SpeechTrack, fps: int):
        self.timeline = timeline
        self.track = track
        self.fps = int(fps)
        self.duration_ms = float(timeline.duration_ms)
        self.frame_count = frame_count(self.duration_ms, self.fps)
        self.pending = getattr(timeline, "pending", None)

    def time_of(self, index: int) -> float:
        return index * 1000.0 / self.fps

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


def build_program(doc, utterances: UtteranceCache, *, fps: int | None = None, events=None,
                  length_ms: float | None = None) -> Program:
    """Resolve the document with the voice's talk timing and the events, and speak it."""
    timeline = parts.resolve_timeline(doc, events=events, timing=utterances, fps=fps)
    fps = int(round(fps or getattr(timeline, "fps", None) or 25))
    track = SpeechTrack(timeline, utterances, fps, length_ms=length_ms)
    splitter = StorySplitter(timeline, track, fps)
    return Program(timeline, splitter, track, TrackAudioKernel(track.audio, track.sample_rate, fps))

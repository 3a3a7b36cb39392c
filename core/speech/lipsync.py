"""The viseme track: per video frame, a weight for each viseme, placed by the phoneme times.

Thesis eq. 6.4–6.5 give each diphone int(DiphoneTime / FrameTime) frames, which loses the
remainder every time and lets the mouth drift from the sound. Here the rounding is carried
forward: a segment's first frame is round(start · fps) of its *absolute* start time, so the
remainders never accumulate, every segment starts within half a frame of its sound, and the
frames add up to the audio's frame count (core.speech.blocks.frame_count).

1. Consecutive phonemes with the same viseme merge into one segment.
2. Segments get frames by the carried-forward rounding; frame k then shows the segment that
   sounds at its centre, (k + ½) / fps.
3. A segment shorter than a frame that got no frame (a quick p or f) takes the frame whose
   interval holds its centre, if that frame's segment keeps at least one other frame: lips
   should close for a p even at 24 fps.
4. Co-articulation-lite (like Rhubarb's tweens): each keyed run fades in and out over `fade_ms`
   centred on its boundaries, and the weights are sampled at frame centres and normalized. The
   fade is capped below two frames, so a frame's own key viseme always has the largest weight.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from core.speech.blocks import frame_count, frame_count_ms, frame_rate
from core.speech.types import Phoneme, Utterance
from core.speech.visemes import MPEG4_VISEMES, THESIS_VISEMES, visemes_for

DEFAULT_FADE_MS = 60.0


@dataclass(frozen=True)
class Segment:
    viseme: str | int
    start_ms: float
    end_ms: float


@dataclass
class VisemeTrack:
    """`weights[k, j]`: weight of `visemes[j]` in frame k (rows sum to 1); `keys[k]`: the index of
    frame k's key (dominant) viseme; `segments`: the merged viseme segments in sound time."""

    fps: float
    visemes: tuple
    weights: np.ndarray
    keys: np.ndarray
    segments: list[Segment]

    @property
    def n_frames(self) -> int:
        return len(self.keys)

    def key(self, frame: int):
        return self.visemes[self.keys[frame]]

    def frame(self, k: int, min_weight: float = 1e-3) -> dict:
        row = self.weights[k]
        keep = row >= min_weight
        total = row[keep].sum()
        return {self.visemes[j]: float(row[j] / total) for j in np.flatnonzero(keep)}

    def frames(self, min_weight: float = 1e-3) -> list[dict]:
        """Per frame, {viseme: weight} without the negligible ones (weights sum to 1)."""
        return [self.frame(k, min_weight) for k in range(self.n_frames)]

    def key_runs(self) -> list[tuple[object, int, int]]:
        """(viseme, first frame, end frame exclusive) of each run of equal key visemes."""
        if not self.n_frames:
            return []
        change = np.flatnonzero(np.diff(self.keys)) + 1
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change, [self.n_frames]])
        return [(self.visemes[self.keys[a]], int(a), int(b)) for a, b in zip(starts, ends)]

    def fap1(self) -> list[tuple[int, int, int]]:
        """For an MPEG-4 track: per frame (viseme_select1, viseme_select2, viseme_blend 0–63),
        the two heaviest visemes, blend 63 meaning the first only."""
        order = np.argsort(-self.weights, axis=1)
        rows = np.arange(self.n_frames)
        w1, w2 = self.weights[rows, order[:, 0]], self.weights[rows, order[:, 1]]
        blend = np.rint(63 * w1 / np.maximum(w1 + w2, 1e-12)).astype(int)
        return [(int(self.visemes[a]), int(self.visemes[b]) if w > 0 else int(self.visemes[a]), int(c))
                for a, b, w, c in zip(order[:, 0], order[:, 1], w2, blend)]


def viseme_segments(phonemes: Sequence[Phoneme], kind: str = "thesis") -> list[Segment]:
    """Phonemes to viseme segments, consecutive equal visemes merged. kind: "thesis" or "mpeg4"."""
    col = _column(kind)
    out: list[Segment] = []
    for p in phonemes:
        if p.end_ms <= p.start_ms:
            continue
        v = visemes_for(p.symbol)[col]
        if out and out[-1].viseme == v and abs(out[-1].end_ms - p.start_ms) < 1e-6:
            out[-1] = Segment(v, out[-1].start_ms, p.end_ms)
        else:
            out.append(Segment(v, p.start_ms, p.end_ms))
    return out


def _column(kind: str) -> int:
    if kind not in ("thesis", "mpeg4"):
        raise ValueError(f"viseme kind must be 'thesis' or 'mpeg4', not {kind!r}")
    return 0 if kind == "thesis" else 1


def viseme_track(phonemes: Sequence[Phoneme], duration_ms: float, fps, *, kind: str = "thesis",
                 fade_ms: float = DEFAULT_FADE_MS, n_frames: int | None = None) -> VisemeTrack:
    """The track of `phonemes` over `duration_ms` at `fps` (29.97 is NTSC-exact).

    `n_frames` defaults to the frames the duration spans; pass blocks.frame_count of the audio
    (as `track_for_utterance` does) to match the audio blocks exactly."""
    rate = float(frame_rate(fps))
    frame_ms = 1000.0 / rate
    n = frame_count_ms(duration_ms, fps) if n_frames is None else int(n_frames)
    visemes = tuple(THESIS_VISEMES) if kind == "thesis" else tuple(sorted(MPEG4_VISEMES))
    silence = visemes.index("NULL" if kind == "thesis" else 0)
    segments = viseme_segments(phonemes, kind)
    if n == 0:
        return VisemeTrack(rate, visemes, np.zeros((0, len(visemes))), np.zeros(0, int), segments)

    seg_idx = _snap(segments, n, rate)
    _give_short_segments_a_frame(segments, seg_idx, n, rate)
    keys = np.array([visemes.index(segments[i].viseme) if i >= 0 else silence for i in seg_idx])
    weights = _blend(keys, len(visemes), frame_ms, fade_ms)
    return VisemeTrack(rate, visemes, weights, keys, segments)


def track_for_utterance(utt: Utterance, fps, *, kind: str = "thesis",
                        fade_ms: float = DEFAULT_FADE_MS) -> VisemeTrack:
    return viseme_track(utt.phonemes, utt.duration_ms, fps, kind=kind, fade_ms=fade_ms,
                        n_frames=frame_count(len(utt.audio), utt.sample_rate, fps))


def _snap(segments: list[Segment], n: int, rate: float) -> np.ndarray:
    """Frame → segment index by eq. 6.4–6.5 carried forward (-1 where no segment sounds)."""
    seg_idx = np.full(n, -1, dtype=int)
    for i, s in enumerate(segments):
        a = min(max(int(np.floor(s.start_ms * rate / 1000.0 + 0.5)), 0), n)
        b = min(max(int(np.floor(s.end_ms * rate / 1000.0 + 0.5)), 0), n)
        seg_idx[a:b] = i
    if segments:  # the last frame may start after the last phoneme's rounded end
        last = int(np.floor(segments[-1].end_ms * rate / 1000.0 + 0.5))
        if last < n and segments[-1].end_ms * rate / 1000.0 > n - 1:
            seg_idx[last:] = len(segments) - 1
    return seg_idx


def _give_short_segments_a_frame(segments, seg_idx: np.ndarray, n: int, rate: float) -> None:
    counts = np.bincount(seg_idx[seg_idx >= 0], minlength=len(segments))
    # lips first (they must be seen to close), then the longer of the rest
    order = sorted((i for i in range(len(segments)) if counts[i] == 0),
                   key=lambda i: (segments[i].viseme not in ("m", "v", 1, 2),
                                  segments[i].start_ms - segments[i].end_ms))
    for i in order:
        centre = 0.5 * (segments[i].start_ms + segments[i].end_ms)
        k = min(max(int(centre * rate / 1000.0), 0), n - 1)
        owner = seg_idx[k]
        if owner >= 0 and counts[owner] < 2:
            continue
        if owner >= 0:
            counts[owner] -= 1
        seg_idx[k], counts[i] = i, 1


def _blend(keys: np.ndarray, n_visemes: int, frame_ms: float, fade_ms: float) -> np.ndarray:
    """Trapezoid weights of each key run, fading over `fade` centred on its edges, sampled at
    frame centres; the fade stays under two frames so each frame's key keeps the largest weight."""
    n = len(keys)
    fade = min(max(float(fade_ms), 0.0), 1.8 * frame_ms)
    weights = np.zeros((n, n_visemes))
    change = np.flatnonzero(np.diff(keys)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [n]])
    centres = (np.arange(n) + 0.5) * frame_ms
    reach = int(np.ceil(fade / frame_ms)) + 1
    for a, b in zip(starts, ends):
        lo, hi = max(a - reach, 0), min(b + reach, n)
        t = centres[lo:hi]
        t0, t1 = a * frame_ms, b * frame_ms
        if fade > 0:
            up = np.ones_like(t) if a == 0 else np.clip((t - t0) / fade + 0.5, 0, 1)
            down = np.ones_like(t) if b == n else np.clip((t1 - t) / fade + 0.5, 0, 1)
            w = np.minimum(up, down)
        else:
            w = ((t >= t0) & (t < t1)).astype(float)
        weights[lo:hi, keys[a]] += w
    weights /= weights.sum(axis=1, keepdims=True)
    return weights

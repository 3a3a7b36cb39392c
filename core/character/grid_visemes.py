"""Viseme samples of GRID speaker s1 at each phoneme's articulatory peak, for the demo's FTFs.

The first demo library took the frame at an estimated phoneme time (eSpeak's durations spread
over the word) against the middle of the leading silence (lips apart in some clips), and its
visemes opened 15-60% less than the speaker does at their peaks (E 0.065 eye separations
against 0.126, a 0.092 against 0.136). Here:
* every frame of a clip is tracked (dlib's 68 points on the frame upsampled twice, so the lips
  land on half pixels: at GRID's 47 px eye separation one pixel is 0.02 of it);
* phonemes are timed on the clip's own sound (core.speech.diphone.align: eSpeak's rendering
  warped onto the recording by DTW, word by word between the .align file's word times);
* within each phoneme's span the frame where the viseme peaks is taken: the widest inner-lip
  opening for the vowels, the narrowest for m (p b m) and v (f v), the narrowest mouth for
  u (rounding, w), the middle frame for n (t d s l k r…, whose lips follow their neighbours);
* the neutral face of a clip is a frame of its silences with the lips at rest (neutral_frame).

Openings are inner-lip gaps at the mouth's middle in eye separations (IOD) of that frame, so the
FTF's opening (`ftf_opening`) can be checked against what the frames show (`typical_opening`).
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.face.align import interocular
from core.face.features import FaceFeatures

FRAME_MS = 40.0            # GRID video is 25 fps; frame k shows time 40 k ms
UPSAMPLE = 2               # dlib's points are whole pixels of the image it is given
OPEN = ("A", "a", "E", "e", "i", "o")
CLOSED = ("m", "v")        # the lips meet (m) or the lower lip touches the upper teeth (v)
ROUNDED = ("u",)
SPAN_MARGIN_MS = 20.0      # half a frame: sound and picture may be a few ms apart
TRIM = 0.2                 # core.face.ftf's trimmed mean: 20% off each side


@dataclass
class Sample:
    viseme: str
    neutral: FaceFeatures      # the clip's neutral face (image pixels)
    peak: FaceFeatures         # the face at the viseme's peak frame
    name: str                  # "GRID s1 bbaf2n@37"
    opening: float             # peak inner-lip opening minus the neutral's, in IOD
    centre_opening: float      # the same at the phoneme's middle frame


def lip_opening(f: FaceFeatures) -> float:
    """Inner-lip gap at the middle of the mouth in the face's own eye separations."""
    from core.render.face_model import mouth_opening
    return mouth_opening(f) / interocular(f)


def mouth_width(f: FaceFeatures) -> float:
    pts = f.lines["HighLipTop"].points
    return float(np.ptp(pts[:, 0])) / interocular(f)


def ftf_opening(ftf) -> float:
    """How far an FTF opens the lips, in IOD (its vectors are in the face frame: IOD 1)."""
    from core.render.face_model import mouth_opening
    return mouth_opening(ftf.destination()) - mouth_opening(ftf.source)


def trimmed_mean(values, trim: float = TRIM) -> float:
    v = np.sort(np.asarray(values, dtype=np.float64))
    k = int(trim * len(v)) if len(v) >= 3 else 0
    return float(v[k:len(v) - k].mean())


def typical_opening(samples: list[Sample]) -> float:
    """The speaker's typical opening of a viseme: the samples' trimmed mean, the same robust
    average core.face.ftf.learn takes of the vectors."""
    return trimmed_mean([s.opening for s in samples])


# ---- tracking ----------------------------------------------------------------------------------
def decode_frames(video: Path) -> list[np.ndarray]:
    import av  # noqa: PLC0415 - PyAV bundles FFmpeg
    try:
        with av.open(str(video)) as c:
            return [np.ascontiguousarray(f.to_ndarray(format="rgb24")) for f in c.decode(video=0)]
    except (OSError, av.error.FFmpegError) as exc:
        raise ShowFaceError(f"cannot decode the video: {exc}", file=video) from None


def track_frame(frame: np.ndarray) -> FaceFeatures | None:
    """The features of one video frame (None where dlib finds no face)."""
    import cv2  # noqa: PLC0415
    from core.face.detect import detect_landmarks, features_from_landmarks
    big = cv2.resize(frame, None, fx=UPSAMPLE, fy=UPSAMPLE, interpolation=cv2.INTER_CUBIC)
    try:
        pts = detect_landmarks(big, upsample=0)
    except ShowFaceError:
        try:
            pts = detect_landmarks(big, upsample=1)
        except ShowFaceError:
            return None
    h, w = frame.shape[:2]
    return features_from_landmarks(pts / UPSAMPLE, (w, h))


def track_clip(video: Path) -> list[FaceFeatures | None]:
    return [track_frame(f) for f in decode_frames(video)]


# ---- phonemes and peaks --------------------------------------------------------------------------
def clip_phonemes(grid: Path, clip: str, espeak=None) -> list[tuple[str, float, float]]:
    """(thesis viseme, start ms, end ms) of each phoneme, timed on the clip's sound."""
    from core.speech.diphone.align import align_recording
    from core.speech.diphone.grid import load_grid_clip
    from core.speech.visemes import is_pause, thesis_viseme
    rec = load_grid_clip(grid, clip)
    phs = align_recording(rec.audio, rec.sample_rate, rec.transcript, rec.words, espeak=espeak)
    return [(thesis_viseme(p.symbol), p.start_ms, p.end_ms) for p in phs if not is_pause(p.symbol)]


def span_frames(start_ms: float, end_ms: float, count: int) -> list[int]:
    """Frames shown during [start, end] grown by SPAN_MARGIN_MS each side; at least the frame
    nearest the middle."""
    lo, hi = start_ms - SPAN_MARGIN_MS, end_ms + SPAN_MARGIN_MS
    ks = [k for k in range(count) if lo <= k * FRAME_MS <= hi]
    mid = int(round((start_ms + end_ms) / 2 / FRAME_MS))
    return ks or ([mid] if 0 <= mid < count else [])


def peak_frame(viseme: str, frames: list[int], track: list[FaceFeatures | None]) -> int | None:
    """The frame of `frames` where the viseme is at its fullest (see the module doc)."""
    ok = [k for k in frames if track[k] is not None]
    if not ok:
        return None
    if viseme in OPEN:
        return max(ok, key=lambda k: lip_opening(track[k]))
    if viseme in CLOSED:
        return min(ok, key=lambda k: lip_opening(track[k]))
    if viseme in ROUNDED:
        return min(ok, key=lambda k: mouth_width(track[k]))
    return ok[len(ok) // 2]


def neutral_frame(phonemes: list[tuple[str, float, float]], track) -> int | None:
    """The face at rest: among the frames of the silences before and after the speech (a frame
    clear of it), the one at the lower quartile of opening. Some clips start with the lips
    apart (a breath before speaking: 0.14 IOD in bgah1s), which as the neutral made every viseme
    of the clip open less; the lower quartile, not the least, keeps one bad fit out. (The
    median opening at the clip's m peaks is no better a rest: at 25 fps the frames often miss
    the closure, and it is 0.04-0.10 IOD.)"""
    if not phonemes:
        return None
    first, last = phonemes[0][1], phonemes[-1][2]
    ks = [k for k in range(len(track)) if track[k] is not None
          and (k * FRAME_MS < first - FRAME_MS or k * FRAME_MS > last + FRAME_MS)]
    if not ks:
        return None
    ks.sort(key=lambda k: lip_opening(track[k]))
    return ks[len(ks) // 4]


def clip_samples(grid: Path, clip: str, espeak=None) -> list[Sample]:
    track = track_clip(grid / "video" / f"{clip}.mpg")
    phonemes = clip_phonemes(grid, clip, espeak)
    n = neutral_frame(phonemes, track)
    if n is None:
        return []
    neutral = track[n]
    rest = lip_opening(neutral)
    out = []
    for vis, a, b in phonemes:
        if vis == "NULL":
            continue
        ks = span_frames(a, b, len(track))
        k = peak_frame(vis, ks, track)
        if k is None:
            continue
        mid = min(ks, key=lambda j: abs(j * FRAME_MS - (a + b) / 2))
        centre = lip_opening(track[mid]) - rest if track[mid] is not None else np.nan
        out.append(Sample(vis, neutral, track[k], f"GRID s1 {clip}@{k}",
                          lip_opening(track[k]) - rest, float(centre)))
    return out


def grid_clips(grid: Path) -> list[str]:
    from core.speech.diphone.grid import grid_ids
    return grid_ids(grid)


def viseme_samples(grid: Path, clips: list[str] | None = None, progress=None) -> dict[str, list[Sample]]:
    """viseme -> its samples over the clips (all of GRID s1's by default)."""
    from core.speech.diphone.align import default_espeak
    espeak = default_espeak()
    clips = grid_clips(grid) if clips is None else clips
    out: dict[str, list[Sample]] = defaultdict(list)
    for i, clip in enumerate(clips):
        for s in clip_samples(grid, clip, espeak):
            out[s.viseme].append(s)
        if progress is not None:
            progress((i + 1) / len(clips))
    return dict(out)


def learn_viseme(samples: list[Sample], state: str):
    """The FTF of one viseme from its samples (core.face.ftf.learn: rigid head motion removed
    on the eyes and nose, symmetrized, 20%-trimmed mean over the samples). For m and v the
    lips meet, or the lower lip touches the upper teeth: their inner-lip gap is held at the
    neutral's where the frames show more (25 fps often misses the closure by a pixel)."""
    from core.face.ftf import learn
    ftf = learn([(s.neutral, s.peak) for s in samples], state, models=[s.name for s in samples])
    return held_closed(ftf) if state.split(":")[-1] in CLOSED else ftf


def _gap_excess(ftf, line: str, other: str) -> np.ndarray:
    """At each point of `line`, how much further it lies from `other` in the FTF's destination
    than in its source (vertical, face frame; 0 where it lies nearer)."""
    src, dst = ftf.source, ftf.destination()

    def gap(f):
        o = f.lines[other].points[np.argsort(f.lines[other].points[:, 0])]
        p = f.lines[line].points
        return np.abs(p[:, 1] - np.interp(p[:, 0], o[:, 0], o[:, 1]))
    return np.maximum(gap(dst) - gap(src), 0.0)


def held_closed(ftf):
    """`ftf` with each inner lip moved back half of any opening beyond the source's."""
    top, bottom = "HighLipBottom", "LowLipTop"
    if top not in ftf.mapping.lines or bottom not in ftf.mapping.lines:
        return ftf
    down = _gap_excess(ftf, top, bottom) / 2
    up = _gap_excess(ftf, bottom, top) / 2
    ftf.mapping.lines[top].points[:, 1] += down
    ftf.mapping.lines[bottom].points[:, 1] -= up
    return ftf


def opening_table(samples: dict[str, list[Sample]], ftfs: dict) -> list[dict]:
    """Per viseme: sample count, measured openings (peak trimmed mean and median, phoneme-centre
    median) and the FTF's, all in IOD."""
    rows = []
    for vis in sorted(set(samples) | {k.split(":")[1] for k in ftfs}):
        ss = samples.get(vis, [])
        ftf = ftfs.get(f"viseme:{vis}")
        rows.append({
            "viseme": vis, "samples": len(ss),
            "peak": round(typical_opening(ss), 3) if ss else None,
            "peak_median": round(float(np.median([s.opening for s in ss])), 3) if ss else None,
            "centre_median": round(float(np.nanmedian([s.centre_opening for s in ss])), 3) if ss else None,
            "ftf": round(ftf_opening(ftf), 3) if ftf is not None else None})
    return rows

"""The viseme track: frame count right at any fps, no viseme more than half a frame from its
sound, smooth blends between visemes."""
from __future__ import annotations

import numpy as np
import pytest

from core.speech.blocks import audio_blocks, frame_count, frame_rate
from core.speech.espeak import EspeakVoice
from core.speech.lipsync import track_for_utterance, viseme_segments, viseme_track
from core.speech.types import Phoneme

TEXT = ("Peter bought a big blue map, then he sat by the fire and thought about the trip. "
        "Five men moved the heavy boxes while we waited; nobody spoke for a minute.")
FPS = [24, 25, 30, 29.97]


@pytest.fixture(scope="module")
def utt():
    return EspeakVoice("en-us").synthesize(TEXT)


def _distance_ms(t, seg):
    return max(seg.start_ms - t, 0.0, t - seg.end_ms)


@pytest.mark.parametrize("fps", FPS)
def test_frame_count_matches_the_audio(utt, fps):
    track = track_for_utterance(utt, fps)
    assert track.n_frames == frame_count(len(utt.audio), utt.sample_rate, fps)
    assert track.n_frames == len(list(audio_blocks(utt.audio, utt.sample_rate, fps)))
    assert track.weights.shape == (track.n_frames, 11)
    np.testing.assert_allclose(track.weights.sum(axis=1), 1.0)
    frames = track.frames()
    assert len(frames) == track.n_frames
    assert all(abs(sum(f.values()) - 1) < 1e-9 for f in frames)


@pytest.mark.parametrize("fps", FPS)
def test_no_viseme_is_more_than_half_a_frame_from_its_sound(utt, fps):
    track = track_for_utterance(utt, fps)
    frame_ms = 1000 / float(frame_rate(fps))
    segs = track.segments
    for k in range(track.n_frames):
        centre = (k + 0.5) * frame_ms
        v = track.key(k)
        nearest = min(_distance_ms(centre, s) for s in segs if s.viseme == v)
        assert nearest <= frame_ms / 2 + 1e-6, (k, v, nearest)
        # and the key viseme is the heaviest in its frame
        assert max(track.frame(k), key=track.frame(k).get) == v


@pytest.mark.parametrize("fps", FPS)
def test_rounding_is_carried_forward_not_accumulated(utt, fps):
    """Each run of the key track starts within half a frame of its segment's sound (one more
    frame only where a shorter-than-a-frame neighbour took the frame), at the end as at the start."""
    track = track_for_utterance(utt, fps)
    frame_ms = 1000 / float(frame_rate(fps))
    runs = track.key_runs()
    assert len(runs) > 0.5 * len(track.segments)
    errors = []
    for v, a, _b in runs:
        candidates = [s for s in track.segments if s.viseme == v]
        err = min(abs(a * frame_ms - s.start_ms) for s in candidates)
        errors.append(err / frame_ms)
    errors = np.array(errors[1:])
    assert np.median(errors) < 0.5
    assert np.mean(errors <= 0.5 + 1e-9) > 0.8
    assert errors.max() <= 1.5 + 1e-9
    # no drift: the last quarter of the talk is as well placed as the first
    q = len(errors) // 4
    assert np.mean(errors[-q:]) < np.mean(errors[:q]) + 0.25


def test_short_lip_closures_are_seen(utt):
    """A p or b shorter than a frame still closes the lips for a frame at 24 fps."""
    track = track_for_utterance(utt, 24)
    frame_ms = 1000 / 24
    keyed = {a for v, a, b in track.key_runs() if v == "m"}
    closures = [s for s in track.segments if s.viseme == "m"]
    assert any(s.end_ms - s.start_ms < frame_ms for s in closures)
    assert len(keyed) >= 0.9 * len(closures)


def test_visemes_blend_across_changes(utt):
    track = track_for_utterance(utt, 25)
    changes = np.flatnonzero(np.diff(track.keys)) + 1
    blended = 0
    for k in changes:
        before, after = track.visemes[track.keys[k - 1]], track.visemes[track.keys[k]]
        f = track.frame(k)
        if before in f and f[after] < 1:
            blended += 1
    assert blended > 0.9 * len(changes)
    hard = track_for_utterance(utt, 25, fade_ms=0)
    assert set(np.unique(hard.weights)) <= {0.0, 1.0}
    assert np.array_equal(hard.keys, track.keys)


def test_silent_frames_are_quiet_and_vowel_frames_loud(utt):
    track = track_for_utterance(utt, 25)
    rms = np.array([np.sqrt(np.mean(b ** 2)) if len(b) else 0.0
                    for b in audio_blocks(utt.audio, utt.sample_rate, 25)])
    keys = [track.key(k) for k in range(track.n_frames)]
    silent = rms[[k for k, v in enumerate(keys) if v == "NULL"]]
    open_ = rms[[k for k, v in enumerate(keys) if v in ("A", "a", "e", "o")]]
    assert len(silent) >= 5 and len(open_) >= 20
    assert np.median(silent) < 0.1 * np.median(open_)


def test_mpeg4_track_and_fap1(utt):
    track = track_for_utterance(utt, 25, kind="mpeg4")
    assert track.visemes == tuple(range(15))
    fap = track.fap1()
    assert len(fap) == track.n_frames
    for (v1, v2, blend), k in zip(fap, range(track.n_frames)):
        assert v1 == track.key(k) and 32 <= blend <= 63 and 0 <= v2 <= 14
    assert fap[0][0] == 0          # starts in silence


def test_hand_made_phonemes_at_ntsc():
    # 10 phonemes of 33.3667 ms: exactly one NTSC frame each, alternating lips and vowel
    d = 1001 / 30
    ph = [Phoneme("m" if i % 2 else "a", i * d, (i + 1) * d) for i in range(10)]
    track = viseme_track(ph, 10 * d, 29.97, fade_ms=0)
    assert [track.key(k) for k in range(track.n_frames)] == ["a", "m"] * 5
    assert len(viseme_segments(ph)) == 10
    merged = viseme_segments([Phoneme("p", 0, 10), Phoneme("b", 10, 30), Phoneme("a", 30, 50)])
    assert [(s.viseme, s.start_ms, s.end_ms) for s in merged] == [("m", 0, 30), ("a", 30, 50)]

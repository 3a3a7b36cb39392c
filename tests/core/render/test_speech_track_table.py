"""core.render.speech_track's per-frame viseme table: each talk's track is built from a few
frames before the talk, not from the story's frame 0, so a long story costs talks x talk length,
not talks x story length — and the table is the one a track from frame 0 gives, to the weight."""
from __future__ import annotations

import math
import random
from fractions import Fraction

import pytest

from core.fml import parse
from core.render import parts, speech_track
from core.render.clock import frames_in_ms
from core.render.speech_track import SpeechTrack, UtteranceCache
from core.speech.blocks import frame_rate
from core.speech.lipsync import viseme_track
from core.speech.types import Phoneme

WORDS = "hello there I am showface maybe mama baba turn my head and nod what a day".split()


def _story(n_acts: int, talks: int, seed: int = 3) -> str:
    rng = random.Random(seed)
    acts = "".join(
        "<act><seq>" + "".join(
            f"<talk>{' '.join(rng.choice(WORDS) for _ in range(rng.randint(1, 5)))}</talk>"
            for _ in range(talks)) + "</seq></act>" for _ in range(n_acts))
    return f"<fml><story>{acts}</story></fml>"


def _from_frame_zero(track: SpeechTrack) -> list[dict[str, float]]:
    """The table as a track from frame 0 for every talk gives it (the definition)."""
    num, den = track.rate.numerator, track.rate.denominator
    n = math.ceil(Fraction(len(track.audio) * num, track.sample_rate * den)) + 1
    table: list[dict[str, float]] = [{} for _ in range(n)]
    for talk in track.talks:
        phs = [Phoneme("_", 0.0, talk.start_ms)] if talk.start_ms > 0 else []
        phs += [Phoneme(s, a, b) for s, a, b in talk.phonemes]
        vt = viseme_track(phs, talk.end_ms, track.rate,
                          n_frames=min(n, int(math.ceil(frames_in_ms(talk.end_ms, track.rate)))))
        for k in range(int(frames_in_ms(talk.start_ms, track.rate)), vt.n_frames):
            for name, w in vt.frame(k).items():
                if name != "NULL":
                    table[k][name] = min(1.0, table[k].get(name, 0.0) + w)
    return table


@pytest.fixture(scope="module")
def cache(demo):
    return UtteranceCache(demo.voice())


@pytest.mark.parametrize("fps", [25, 29.97, 24])
def test_table_is_the_one_a_track_from_frame_zero_gives(cache, fps):
    doc = parse(_story(6, 6))
    timeline = parts.resolve_timeline(doc, timing=cache, fps=frame_rate(fps))
    track = SpeechTrack(timeline, cache, frame_rate(fps))
    want = _from_frame_zero(track)
    assert len(track._frames) == len(want) > 200
    for k, (got, ref) in enumerate(zip(track._frames, want)):
        assert got.keys() == ref.keys(), k
        assert all(abs(got[v] - ref[v]) < 1e-9 for v in ref), k


def test_frames_built_grow_with_the_talks_not_with_the_story(cache, monkeypatch):
    built = []

    def counting(*args, **kw):
        out = viseme_track(*args, **kw)
        built.append(out.n_frames)
        return out
    monkeypatch.setattr(speech_track, "viseme_track", counting)
    doc = parse(_story(20, 5))
    timeline = parts.resolve_timeline(doc, timing=cache, fps=frame_rate(25))
    track = SpeechTrack(timeline, cache, frame_rate(25))
    spoken = sum(math.ceil(frames_in_ms(t.end_ms - t.start_ms, track.rate)) for t in track.talks)
    assert len(built) == len(track.talks) == 100
    # each talk's own frames plus a few silent ones before it (a track from frame 0 would
    # build about talks / 2 times the story's frames here)
    assert sum(built) <= spoken + len(track.talks) * (speech_track._LEAD_FRAMES + 2)
    assert sum(built) < 0.2 * len(track.talks) * len(track._frames)

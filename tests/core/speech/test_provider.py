"""Voices by spec, and the FML talk-timing/viseme provider."""
from __future__ import annotations

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.speech.espeak import EspeakVoice
from core.speech.provider import SpeechTalkTiming, default_provider
from core.speech.voices import Voice, espeak_voice_names, load_voice


class CountingVoice:
    """eSpeak, counting how often it is asked to speak."""

    def __init__(self):
        self.inner, self.calls = EspeakVoice(), 0

    @property
    def name(self):
        return "counting"

    def synthesize(self, text):
        self.calls += 1
        return self.inner.synthesize(text)


@pytest.mark.parametrize("spec, expected", [
    ("espeak", "espeak:en-us"), (None, "espeak:en-us"), ("espeak:en-gb", "espeak:en-gb"),
    ("espeak:en-us+f3", "espeak:en-us+f3"), ("de", "espeak:de"), ("espeak:", "espeak:en-us")])
def test_load_voice_specs(spec, expected):
    v = load_voice(spec)
    assert isinstance(v, Voice) and v.name == expected


def test_load_voice_rate_pitch_and_errors(tmp_path):
    fast = load_voice("espeak", rate=300).synthesize("one two three four five")
    slow = load_voice("espeak", rate=100).synthesize("one two three four five")
    assert fast.duration_ms < 0.6 * slow.duration_ms
    with pytest.raises(ShowFaceError, match="no voice"):
        load_voice("espeak:xx-nope")
    with pytest.raises(ShowFaceError, match="no diphone voice folder"):
        load_voice(str(tmp_path / "missing"))
    with pytest.raises(ShowFaceError, match="no diphone voice folder"):
        load_voice("diphone:" + str(tmp_path / "missing"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(ShowFaceError):
        load_voice(str(tmp_path / "empty"))
    assert "en-us" in espeak_voice_names()


def test_a_diphone_voice_folder_loads_and_speaks(tmp_path):
    bank_mod = pytest.importorskip("core.speech.diphone.bank")
    text = "We sat in the sun and read the news."
    rec = EspeakVoice("en-us", rate=150, pitch=35).synthesize(text)
    bank = bank_mod.build_bank([(rec.audio, rec.sample_rate, text)], name="test speaker")
    bank.save(tmp_path / "voice")
    voice = load_voice(str(tmp_path / "voice"))
    assert isinstance(voice, Voice)
    utt = voice.synthesize("the sun")
    assert len(utt.audio) > 0 and utt.phonemes
    with pytest.raises(ShowFaceError, match="eSpeak voices only"):
        load_voice(str(tmp_path / "voice"), rate=200)


def test_provider_durations_and_cache():
    voice = CountingVoice()
    timing = SpeechTalkTiming(voice)
    short = timing.duration_ms("Hi.")
    long = timing.duration_ms("Hello there, it is a lovely morning for a long walk by the sea.")
    assert 200 < short < long and long > 2500
    assert timing.duration_ms("  Hi. ") == short         # whitespace does not matter
    assert voice.calls == 2                              # each text spoken once
    assert timing.utterance("Hi.").duration_ms == short


def test_provider_visemes_cover_the_talk_in_order():
    timing = SpeechTalkTiming("espeak")
    text = "Bob fed five thin cats."
    natural = timing.duration_ms(text)
    for duration in (None, 0.5 * natural, 2.0 * natural):
        spans = timing.visemes(text, duration)
        total = natural if duration is None else duration
        assert spans[0][1] == 0.0 and spans[-1][2] == pytest.approx(total)
        for (v, a, b), (_v2, a2, _b2) in zip(spans, spans[1:]):
            assert 0 <= v <= 14 and a < b and b == pytest.approx(a2)
    vis = [v for v, _a, _b in timing.visemes(text)]
    assert vis[0] == 0 and vis[-1] == 0             # silence around the sentence
    assert 1 in vis and 2 in vis and 3 in vis      # b / f v / th
    thesis = [v for v, _a, _b in timing.thesis_visemes(text)]
    assert {"m", "v", "NULL"} <= set(thesis)
    # stretched spans are the natural ones scaled
    nat, double = timing.visemes(text), timing.visemes(text, 2 * natural)
    assert [v for v, *_ in nat] == [v for v, *_ in double]
    assert double[3][1] == pytest.approx(2 * nat[3][1])


def test_provider_track_matches_duration():
    timing = SpeechTalkTiming("espeak")
    track = timing.track("Good morning", 30, duration_ms=1500)
    assert track.n_frames == 45
    assert track.key(0) == "NULL"


def test_fml_finds_the_provider():
    talk_timing = pytest.importorskip("core.fml.talk_timing")
    duration, visemes = talk_timing.speech_providers()
    assert duration is not None and visemes is not None
    assert isinstance(duration, talk_timing.TalkTiming)
    assert isinstance(visemes, talk_timing.VisemeTiming)
    text = "Hello there"
    assert duration.duration_ms(text, None) == pytest.approx(EspeakVoice().synthesize(text).duration_ms, abs=5)
    spans = visemes.visemes(text, 1000.0, None)
    assert spans[-1][2] == pytest.approx(1000.0)
    assert default_provider() is default_provider()
    assert np.isfinite([a for _, a, _ in spans]).all()

"""The eSpeak NG voice through ctypes: real synthesis, timed phonemes and words."""
from __future__ import annotations

import threading

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.speech.espeak import EspeakVoice, list_variants, list_voices, resolve_voice

SENTENCE = "The quick brown fox jumps over the lazy dog. Then it sleeps, quietly, in the sun."
VOWELS = {"a", "a#", "A:", "A@", "aI", "aU", "@", "@2", "@5", "3", "3:", "e", "E", "eI", "e@",
          "i", "i:", "I", "I2", "i@", "0", "O:", "O@", "oU", "OI", "V", "U", "u:", "U@", "aa"}


@pytest.fixture(scope="module")
def utt():
    return EspeakVoice("en-us").synthesize(SENTENCE)


def _rms(audio, sr, start_ms, end_ms):
    seg = audio[int(start_ms * sr / 1000):int(end_ms * sr / 1000)]
    return float(np.sqrt(np.mean(seg.astype(np.float64) ** 2))) if len(seg) else 0.0


def _f0(audio, sr):
    """Median pitch of the voiced 40 ms frames, by autocorrelation (60-400 Hz)."""
    n, hop = int(0.04 * sr), int(0.02 * sr)
    lo, hi = int(sr / 400), int(sr / 60)
    loud = np.sqrt(np.mean(audio ** 2)) * 0.7
    f0s = []
    for i in range(0, len(audio) - n, hop):
        x = audio[i:i + n] - audio[i:i + n].mean()
        if np.sqrt(np.mean(x ** 2)) < loud:
            continue
        ac = np.correlate(x, x, "full")[n - 1:]
        lag = lo + int(np.argmax(ac[lo:hi]))
        if ac[lag] > 0.5 * ac[0]:
            f0s.append(sr / lag)
    return float(np.median(f0s))


def test_sentence_has_plausible_audio_duration_and_phonemes(utt):
    assert utt.sample_rate == 22050
    assert utt.audio.dtype == np.float32 and np.abs(utt.audio).max() <= 1.0
    words = len(SENTENCE.split())
    seconds = utt.duration_ms / 1000
    # 175 words per minute is ~0.34 s a word; pauses at punctuation add a little
    assert 0.6 * words * 60 / 175 < seconds < 1.6 * words * 60 / 175
    speech = [p for p in utt.phonemes if not p.symbol.startswith("_")]
    letters = sum(c.isalpha() for c in SENTENCE)
    assert 0.5 * letters < len(speech) < 1.1 * letters
    assert sum(p.stressed for p in speech) >= 8


def test_phonemes_tile_the_audio(utt):
    ph = utt.phonemes
    assert ph[0].start_ms == 0
    assert ph[-1].end_ms == pytest.approx(utt.duration_ms)
    for a, b in zip(ph, ph[1:]):
        assert a.end_ms == b.start_ms and a.end_ms > a.start_ms


def test_energy_is_where_the_phonemes_say(utt):
    sr, audio = utt.sample_rate, utt.audio
    inner_pauses = [p for p in utt.phonemes[1:-2] if p.symbol == "_:" and p.end_ms - p.start_ms > 60]
    assert inner_pauses, "the commas and full stop make pauses"
    vowels = [p for p in utt.phonemes if p.symbol in VOWELS and p.end_ms - p.start_ms > 40]
    assert len(vowels) >= 12
    # measure the middle of each segment: sound decays a few ms into a pause
    pause_rms = max(_rms(audio, sr, p.start_ms + 30, p.end_ms - 10) for p in inner_pauses)
    vowel_rms = np.median([_rms(audio, sr, p.start_ms + 10, p.end_ms - 10) for p in vowels])
    assert pause_rms < 0.1 * vowel_rms


def test_words_match_the_text(utt):
    texts = [w.text for w in utt.words]
    # eSpeak says some pairs as one word ("in the"); together they give the text back
    assert " ".join(texts).split() == [w.strip(".,") for w in SENTENCE.split()]
    for a, b in zip(utt.words, utt.words[1:]):
        assert a.start_ms <= a.end_ms <= b.start_ms


def test_rate_and_pitch_change_the_speech():
    text = "Speaking slowly and then quickly changes the length."
    slow = EspeakVoice(rate=120).synthesize(text)
    fast = EspeakVoice(rate=300).synthesize(text)
    assert fast.duration_ms < 0.7 * slow.duration_ms
    low = EspeakVoice(pitch=20).synthesize(text)
    high = EspeakVoice(pitch=90).synthesize(text)
    assert _f0(high.audio, high.sample_rate) > 1.2 * _f0(low.audio, low.sample_rate)


def test_voices_and_variants_are_listed_and_selectable():
    names = {v.name for v in list_voices()}
    assert {"en-us", "de", "fr"} <= names
    assert resolve_voice("en-gb") == "en"        # a language eSpeak lists for the voice "en"
    assert resolve_voice("en-us+f3") == "en-us+f3"
    assert "f3" in list_variants()
    female = EspeakVoice("en-us+f3").synthesize("Hello there, how are you?")
    male = EspeakVoice("en-us").synthesize("Hello there, how are you?")
    assert _f0(female.audio, female.sample_rate) > 1.3 * _f0(male.audio, male.sample_rate)
    german = EspeakVoice("de").synthesize("Guten Morgen")
    assert german.phonemes and german.duration_ms > 300


@pytest.mark.parametrize("bad", ["xx-nope", "en-us+nosuchvariant"])
def test_bad_voice_names_are_user_errors(bad):
    with pytest.raises(ShowFaceError, match="no voice"):
        EspeakVoice(bad)


def test_bad_rate_and_pitch_are_user_errors():
    with pytest.raises(ShowFaceError):
        EspeakVoice(rate=5)
    with pytest.raises(ShowFaceError):
        EspeakVoice(pitch=150)


def test_empty_text_gives_empty_utterance():
    u = EspeakVoice().synthesize("   ")
    assert len(u.audio) == 0 and u.phonemes == [] and u.words == []


def test_threads_share_the_engine_safely():
    texts = [f"Thread number {i} says its own sentence." for i in range(6)]
    expected = {t: [p.symbol for p in EspeakVoice().synthesize(t).phonemes] for t in texts}
    got: dict[str, list[str]] = {}

    def work(t):
        got[t] = [p.symbol for p in EspeakVoice(rate=175).synthesize(t).phonemes]

    threads = [threading.Thread(target=work, args=(t,)) for t in texts]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert got == expected


def test_sound_stops_and_starts_at_the_pause_boundaries():
    """Where the energy envelope falls silent and comes back, against the pause's own times."""
    u = EspeakVoice().synthesize("Ah. Oh, I see. You are here. Mama, go away. Ooh, aha, okay. So, then.")
    sr, audio = u.sample_rate, u.audio.astype(np.float64)
    env = np.sqrt(np.convolve(audio ** 2, np.ones(110) / 110, "same"))   # 5 ms window
    threshold = 0.05 * np.median(env[env > 0.01])
    offsets, onsets = [], []
    for p in u.phonemes[1:-1]:
        if not p.symbol.startswith("_") or p.end_ms - p.start_ms < 50:
            continue
        a, b = int((p.start_ms - 100) * sr / 1000), int((p.end_ms + 100) * sr / 1000)
        quiet = np.flatnonzero(env[a:b] < threshold)
        offsets.append(1000 * (a + quiet[0]) / sr - p.start_ms)
        onsets.append(1000 * (a + quiet[-1] + 1) / sr - p.end_ms)
    assert len(offsets) >= 8
    assert np.max(np.abs(offsets)) < 6.0, offsets        # speech ends where the pause begins
    assert np.median(np.abs(onsets)) < 6.0, onsets       # and mostly starts where it ends


def test_language_switches_are_not_phonemes():
    """eSpeak marks a switch of language inside a sentence with a pseudo-phoneme "(en)"; it has
    no sound of its own and must not become a phoneme with a mouth shape."""
    u = EspeakVoice("fr").synthesize("Bonjour 你好")
    symbols = [p.symbol for p in u.phonemes]
    assert "tS" in symbols                       # "chinese letter", read in English
    assert not [s for s in symbols if s.startswith("(")], symbols
    assert all(a.end_ms == b.start_ms for a, b in zip(u.phonemes, u.phonemes[1:]))
    assert u.phonemes[-1].end_ms == u.duration_ms

"""Diphone voice: alignment, bank, normalization, fallback, voice folder — with real audio
(eSpeak renderings at other pitches and rates, and GRID's recordings of speaker s1)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.speech.diphone.align import align_recording, clean_phonemes
from core.speech.diphone.bank import DiphoneBank, build_bank, cut_diphones, normalize_power
from core.speech.diphone.classes import is_pause, phoneme_distance
from core.speech.diphone.grid import load_grid_clip
from core.speech.diphone.pitch import edge_f0, normalize_pitch
from core.speech.diphone.voice import DiphoneVoice
from core.speech.espeak import EspeakVoice

T1 = "the quick brown fox jumps over the lazy dog"
T2 = "a lazy brown dog jumps over the quick fox"


@pytest.fixture(scope="module")
def recordings():
    r1 = EspeakVoice("en-us", rate=140, pitch=70).synthesize(T1)
    r2 = EspeakVoice("en-us", rate=200, pitch=35).synthesize(T2)
    return [(r1.audio, r1.sample_rate, T1), (r2.audio, r2.sample_rate, T2)], (r1, r2)


@pytest.fixture(scope="module")
def bank(recordings):
    return build_bank(recordings[0], name="test voice")


def test_alignment_finds_the_known_phoneme_times(recordings):
    _, (r1, _) = recordings
    truth = [p for p in clean_phonemes(r1.phonemes) if not is_pause(p.symbol)]
    got = [p for p in align_recording(r1.audio, r1.sample_rate, T1) if not is_pause(p.symbol)]
    assert [p.symbol for p in got] == [p.symbol for p in truth]
    errors = np.abs([g.start_ms - t.start_ms for g, t in zip(got, truth)])
    assert errors.mean() < 10.0, errors      # rendered at 140 wpm / pitch 70, aligned against 175 / 50


def test_alignment_with_grid_word_times(grid):
    clip = load_grid_clip(grid, "bbaf2n")
    phon = align_recording(clip.audio, clip.sample_rate, clip.transcript, clip.words)
    for w in clip.words:   # every phoneme inside a word stays inside it
        inside = [p for p in phon if w.start_ms <= p.start_ms < w.end_ms and not is_pause(p.symbol)]
        assert inside and all(p.end_ms <= w.end_ms + 1e-6 for p in inside)
    sr = clip.sample_rate

    def rms(p):
        seg = clip.audio[int(p.start_ms * sr / 1000):int(p.end_ms * sr / 1000)]
        return float(np.sqrt(np.mean(seg ** 2)))
    vowels = [rms(p) for p in phon if p.symbol in ("I", "u:", "a", "E", "aU")]
    pauses = [rms(p) for p in phon if is_pause(p.symbol)]
    assert np.median(vowels) > 5 * np.median(pauses)


def test_bank_report_and_voice_folder_round_trip(bank, tmp_path):
    report = bank.report
    assert report.recordings == 2 and not report.failed
    assert "k-w" in report.found and report.found["b-r"] == 2   # "brown" is in both sentences
    assert report.missing and all(k not in report.found for k in report.missing)
    bank.save(tmp_path / "v")
    again = DiphoneBank.load(tmp_path / "v")
    assert again.name == "test voice" and len(again.diphones) == len(bank.diphones)
    for a, b in zip(bank.diphones, again.diphones):
        assert a.key == b.key and (a.start, a.boundary, a.end) == (b.start, b.boundary, b.end)
        assert np.array_equal(a.audio, b.audio)
    index = json.loads((tmp_path / "v" / "voice.json").read_text())
    index["format"] = "something else"
    (tmp_path / "v" / "voice.json").write_text(json.dumps(index))
    with pytest.raises(ShowFaceError):
        DiphoneBank.load(tmp_path / "v")
    with pytest.raises(ShowFaceError):
        DiphoneBank.load(tmp_path / "nothing here")


def test_power_normalization_levels_each_phoneme(recordings):
    _, (r1, _) = recordings
    phon = align_recording(r1.audio, r1.sample_rate, T1)
    loud = cut_diphones(r1.audio, r1.sample_rate, phon, "loud")
    quiet = cut_diphones(0.2 * r1.audio, r1.sample_rate, phon, "quiet")
    both = loud + quiet

    def edge(d):
        h = r1.sample_rate // 100
        return float(np.sqrt(np.mean(d.audio[d.end - h:d.end + h] ** 2)))
    before = [edge(a) / edge(b) for a, b in zip(loud, quiet) if not is_pause(a.right)]
    normalize_power(both, r1.sample_rate)
    after = [edge(a) / edge(b) for a, b in zip(loud, quiet) if not is_pause(a.right)]
    assert np.median(before) > 4.0
    assert abs(np.median(after) - 1.0) < 0.1


def test_pitch_normalization_makes_diphones_meet_at_one_pitch(recordings):
    _, (r1, r2) = recordings          # rendered at eSpeak pitch 70 and pitch 35
    sr = r1.sample_rate
    high, low = (cut_diphones(r.audio, sr, align_recording(r.audio, sr, t), t) for r, t in ((r1, T1), (r2, T2)))

    def mismatch():   # pitch step where a diphone of one rendering meets one of the other
        steps = []
        for a in high:
            for b in low:
                if a.right == b.left:
                    fa, fb = edge_f0(a, sr)[1], edge_f0(b, sr)[0]
                    if fa and fb:
                        steps.append(abs(np.log(fa / fb)))
        return np.median(steps), len(steps)
    before, n = mismatch()
    done = normalize_pitch(high + low, sr)
    after, _ = mismatch()
    assert n > 10 and done["shifted"] > 10
    assert before > np.log(1.3)
    assert after < 0.5 * before


def test_missing_diphones_fall_back_by_class_never_to_silence(bank):
    voice = DiphoneVoice(bank)
    text = "she sings in the rain"          # "S-i:", "s-I", "N-z", "r-eI" … are not in the bank
    utt = voice.synthesize(text)
    plan = voice.last_plan
    assert len(plan.substituted) >= 3
    for k, key in plan.substituted.items():  # a stand-in is close in class, never a pause for speech
        left, right = plan.targets[k]
        kl, kr = key.split("-", 1)
        assert phoneme_distance(left, kl) + phoneme_distance(right, kr) < 8
    sr, audio = utt.sample_rate, utt.audio
    overall = np.sqrt(np.mean(audio ** 2))
    for p in utt.phonemes:
        if is_pause(p.symbol):
            continue
        seg = audio[int(p.start_ms * sr / 1000):int(p.end_ms * sr / 1000)]
        assert len(seg) > 0 and np.sqrt(np.mean(seg ** 2)) > 0.03 * overall, p
    assert [p.symbol for p in utt.phonemes if not is_pause(p.symbol)] == \
        [p.symbol for p in clean_phonemes(EspeakVoice().synthesize(text).phonemes) if not is_pause(p.symbol)]


def test_a_diphone_the_bank_cannot_cover_comes_from_espeak(bank):
    voice = DiphoneVoice(bank)
    utt = voice.synthesize("the fox")       # the bank has no pause-to-speech diphone at all
    assert voice.last_plan.from_espeak == [0]
    assert utt.phonemes[1].symbol == "D"
    seg = utt.audio[int(utt.phonemes[1].start_ms * 22.05):int(utt.phonemes[1].end_ms * 22.05)]
    assert np.sqrt(np.mean(seg ** 2)) > 0.003


def test_voice_folder_speaks_the_same(bank, tmp_path):
    voice = DiphoneVoice(bank)
    voice.save(tmp_path / "voice")
    loaded = DiphoneVoice.load(tmp_path / "voice")
    a = voice.synthesize(T2)
    units_a = [(u.key, u.source, u.position) for u in voice.last_plan.units]
    b = loaded.synthesize(T2)    # eSpeak's own timing wobbles by a few ms from call to call
    assert loaded.name == "test voice" and loaded.sample_rate == 22050
    assert units_a == [(u.key, u.source, u.position) for u in loaded.last_plan.units]
    assert abs(len(a.audio) - len(b.audio)) < 0.05 * len(a.audio)
    assert [p.symbol for p in a.phonemes] == [p.symbol for p in b.phonemes]
    assert [w.text for w in a.words] == T2.split()
    ends = [p.end_ms for p in a.phonemes]
    assert ends == sorted(ends) and abs(ends[-1] - a.duration_ms) < 1.0


def test_phonemes_can_follow_espeaks_durations(bank):
    voice = DiphoneVoice(bank, durations="espeak")
    utt = voice.synthesize(T2)
    speech = lambda ps: [p for p in ps if not is_pause(p.symbol)]  # noqa: E731 - end pauses keep their length
    ref = speech(clean_phonemes(EspeakVoice().synthesize(T2).phonemes))
    got = utt.phonemes
    assert [p.symbol for p in speech(got)] == [p.symbol for p in ref]
    d_got = np.array([p.end_ms - p.start_ms for p in speech(got)])
    d_ref = np.array([p.end_ms - p.start_ms for p in ref])
    own = np.array([p.end_ms - p.start_ms for p in speech(DiphoneVoice(bank).synthesize(T2).phonemes)])
    assert np.abs(d_got - d_ref).mean() < 0.25 * np.abs(own - d_ref).mean()
    assert abs(got[-1].end_ms - utt.duration_ms) < 1.0
    sr = utt.sample_rate    # the sound moved with the times: vowels stay loud, pauses quiet
    level = lambda p: np.sqrt(np.mean(utt.audio[int(p.start_ms * sr / 1000):int(p.end_ms * sr / 1000)] ** 2))  # noqa: E731
    vowels = [level(p) for p in got if p.symbol in ("eI", "aU", "V", "oU", "0")]
    assert min(vowels) > 0.02


def test_alignment_without_word_times_finds_grid_words(grid):
    errors = []
    espeak = EspeakVoice()
    for clip_id in ("bbaf2n", "bbbm1s", "bgwh9s", "bris3s"):
        clip = load_grid_clip(grid, clip_id)
        speech = [p for p in align_recording(clip.audio, clip.sample_rate, clip.transcript) if not is_pause(p.symbol)]
        render = espeak.synthesize(clip.transcript)
        rendered = [p for p in clean_phonemes(render.phonemes) if not is_pause(p.symbol)]
        for word, truth in zip(render.words, clip.words):   # the first phoneme of each word
            k = next(i for i, p in enumerate(rendered) if p.start_ms >= word.start_ms - 1.0)
            errors.append(speech[k].start_ms - truth.start_ms)
    assert np.median(np.abs(errors)) < 60.0, np.round(errors)


def test_build_reports_progress_and_can_be_cancelled(recordings):
    seen = []
    build_bank(recordings[0], progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0
    with pytest.raises(ShowFaceError, match="cancelled"):
        build_bank(recordings[0], cancelled=lambda: True)
    with pytest.raises(ShowFaceError):
        build_bank([])


def test_the_fallback_rule_orders_stand_ins_by_class():
    assert phoneme_distance("t", "t") == 0
    assert phoneme_distance("t", "t#") == 1          # same manner, voicing and place
    assert phoneme_distance("t", "d") == 2           # same manner and place
    assert phoneme_distance("t", "g") == 3           # same manner only
    assert phoneme_distance("t", "s") == 4           # both obstruents
    assert phoneme_distance("t", "a") == 6
    assert phoneme_distance("I", "i:") < phoneme_distance("I", "u:")
    assert phoneme_distance("_", "t") == np.inf and phoneme_distance("t", "_") == np.inf

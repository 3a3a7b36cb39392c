"""The optimal-coupling search (thesis §5.2) measurably smooths the joins between diphones, on a
bank built from eSpeak renderings at other pitches and rates and on one built from GRID s1."""
from __future__ import annotations

import numpy as np
import pytest

from core.speech.diphone.bank import build_bank
from core.speech.diphone.coupling import cut_ranges, nominal_coupling, search_coupling
from core.speech.diphone.grid import load_grid_clip
from core.speech.diphone.voice import DiphoneVoice
from core.speech.espeak import EspeakVoice

T1 = "the quick brown fox jumps over the lazy dog"
T2 = "a lazy brown dog jumps over the quick fox"


@pytest.fixture(scope="module")
def espeak_bank():
    r1 = EspeakVoice("en-us", rate=140, pitch=70).synthesize(T1)
    r2 = EspeakVoice("en-us", rate=200, pitch=35).synthesize(T2)
    return build_bank([(r1.audio, r1.sample_rate, T1), (r2.audio, r2.sample_rate, T2)])


def _assert_smoother(report):
    w, wo = report["with_search"], report["without_search"]
    print(report["domain"], "with search", w, "without", wo)
    assert w["joins"] == wo["joins"] > 0
    # each domain smooths what it compares: spectra for "fft", samples (phase) for "time"
    if report["domain"] == "fft":
        assert w["mismatch_spectral_db"] < wo["mismatch_spectral_db"]
    else:
        assert w["mismatch_wave"] < wo["mismatch_wave"]
    # (w["spectral_db"], before against after in the output, is reported but not asserted: it
    # also counts the natural spectral change of wherever the cut lands)


def test_search_smooths_the_resynthesis_of_its_own_transcript(espeak_bank):
    # one instance per diphone ("typical"), so the transcript is rebuilt from both renderings
    voice = DiphoneVoice(espeak_bank, selection="typical", search="fft")
    _assert_smoother(voice.join_report(T1))


def test_time_domain_search_aligns_the_waveforms(espeak_bank):
    voice = DiphoneVoice(espeak_bank, selection="typical", search="time")
    report = voice.join_report(T1)
    assert report["with_search"]["mismatch_wave"] < 0.7 * report["without_search"]["mismatch_wave"]


def test_cuts_stay_in_their_ranges_and_neighbours_join_as_recorded(espeak_bank):
    units = espeak_bank.lookup("b", "r") + espeak_bank.lookup("r", "aU")
    a = next(u for u in units if u.key == "b-r")
    b = next(u for u in units if u.key == "r-aU" and u.follows(a))
    assert search_coupling(a, b) == nominal_coupling(a, b)
    other = next(u for u in units if u.key == "r-aU" and not u.follows(a))
    ra, rb = cut_ranges(a, other)
    for domain in ("fft", "time"):
        j = search_coupling(a, other, domain)
        assert j.searched and j.cut_a in ra and j.cut_b in rb
        assert a.boundary < j.cut_a and j.cut_b < other.boundary


def test_search_smooths_joins_of_a_grid_voice(grid):
    bank = build_bank([load_grid_clip(grid, c) for c in ("bgah1s", "bgaa9a", "bris4p", "bbbs5s")])
    # sentences no clip says. Their mean is asserted: the bank's cuts come from aligning each
    # clip to eSpeak's rendering, whose length depends on what the process spoke before, so one
    # sentence's join can land either side by a fraction of a dB from run to run
    sentences = ("bin red by s nine again", "place blue at a two soon", "lay green with b one now",
                 "set white in g four please")
    for domain in ("fft", "time"):
        # one instance per diphone, so there are joins between units from different clips
        voice = DiphoneVoice(bank, search=domain, selection="typical")
        reports = [voice.join_report(s) for s in sentences]
        key = "mismatch_spectral_db" if domain == "fft" else "mismatch_wave"
        w = [r["with_search"] for r in reports]
        wo = [r["without_search"] for r in reports]
        print(domain, "with search", [x[key] for x in w], "without", [x[key] for x in wo])
        assert all(a["joins"] == b["joins"] > 0 for a, b in zip(w, wo))
        assert np.mean([x[key] for x in w]) < 0.9 * np.mean([x[key] for x in wo])
    best = DiphoneVoice(bank, search="time").join_report("bin red by s nine again")
    assert best["with_search"]["joins"] >= 1   # even the best units need a join here

"""The demo's viseme FTFs carry GRID speaker s1's lip opening at each viseme's peak.

Openings are inner-lip gaps at the mouth's middle in eye separations (IOD). Tolerance: one
pixel of the GRID frames the FTFs are learned from (their eye separation is ~46 px, so 1/46 =
0.022 IOD): the learning (rigid motion removed, resampled onto a reference face, symmetrized,
trimmed mean per point) may move the opening by less than what the frames can show.
"""
from __future__ import annotations

import numpy as np
import pytest

from core.character import grid_visemes as gv
from core.face import ftf as ftf_file

ONE_GRID_PIXEL = 1 / 46
CLIPS = ["bbaf2n", "bgaa9a", "bris3s"]   # 3 of the 20 clips: ~15 s

# Measured on all 20 GRID s1 clips by core.character.grid_visemes (python -m
# core.character.build_demo prints the table; assets/demo/README.md has it): the speaker's
# typical opening beyond his lips at rest, at the viseme's peak (trimmed mean over the samples).
MEASURED = {"A": 0.095, "E": 0.126, "a": 0.136, "e": 0.162, "i": 0.096}


@pytest.fixture(scope="module")
def samples(grid):
    pytest.importorskip("dlib")
    return gv.viseme_samples(grid, CLIPS)


def test_learned_openings_match_the_frames(samples):
    checked = 0
    for vis, got in samples.items():
        if len(got) < 4:
            continue
        ftf = gv.learn_viseme(got, f"viseme:{vis}")
        if vis in gv.CLOSED:
            assert gv.ftf_opening(ftf) <= 0.005, vis
            continue
        measured = gv.typical_opening(got)
        assert abs(gv.ftf_opening(ftf) - measured) <= ONE_GRID_PIXEL, (vis, measured)
        checked += 1
    assert checked >= 3 and "m" in samples and len(samples["m"]) >= 4


def test_peaks_are_where_the_viseme_is_fullest(samples):
    # open vowels: the widest frame of the phoneme, at least its middle frame's opening;
    # the speaker's a and e open clearly more than his b/m closures
    for vis in ("a", "e"):
        assert all(s.opening >= s.centre_opening - 1e-9 for s in samples[vis])
    closed = np.median([s.opening for s in samples["m"]])
    assert min(gv.typical_opening(samples[v]) for v in ("a", "e")) > closed + 3 * ONE_GRID_PIXEL


def test_neutral_is_the_rest_not_a_breath(grid):
    pytest.importorskip("dlib")
    # bgah1s's leading silence has the lips apart (a breath before speaking)
    track = gv.track_clip(grid / "video" / "bgah1s.mpg")
    phonemes = gv.clip_phonemes(grid, "bgah1s")
    k = gv.neutral_frame(phonemes, track)
    silent = [gv.lip_opening(f) for j, f in enumerate(track)
              if f is not None and j * gv.FRAME_MS < phonemes[0][1] - gv.FRAME_MS]
    assert gv.lip_opening(track[k]) < np.median(silent) - ONE_GRID_PIXEL
    assert k * gv.FRAME_MS < phonemes[0][1] or k * gv.FRAME_MS > phonemes[-1][2]


def test_shipped_demo_opens_as_the_speaker(assets):
    lib = {p.stem: ftf_file.load(p) for p in (assets / "demo" / "ftf").glob("viseme_*.json")}
    for vis, measured in MEASURED.items():
        assert gv.ftf_opening(lib[f"viseme_{vis}"]) >= measured - ONE_GRID_PIXEL, vis
    # o is derived from FAP semantics (one GRID sample, 0.145); it opens at least as far
    assert gv.ftf_opening(lib["viseme_o"]) >= 0.145 - ONE_GRID_PIXEL
    for vis in gv.CLOSED:   # m (p b m) and v (f v) keep the lips together
        assert gv.ftf_opening(lib[f"viseme_{vis}"]) <= 0.005, vis
    assert gv.ftf_opening(lib["viseme_NULL"]) == 0

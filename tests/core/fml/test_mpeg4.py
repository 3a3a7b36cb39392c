"""MPEG-4 translation and the .fap file: write, read, and map back."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import core.fml as fml
from core.errors import ShowFaceError
from core.fml import fap_file
from core.fml.fap_file import FapFrame, FapSequence
from core.fml.mpeg4 import AU_PER_DEGREE, faps_to_states, timeline_to_faps
from core.fml.talk_timing import EstimatedVisemes


def tl(story: str, model: str = ""):
    return fml.resolve(fml.parse(f"<fml><model>{model}</model><story>{story}</story></fml>"))


def test_fap_file_write_and_read_back(tmp_path):
    seq = FapSequence("demo", 25, [FapFrame(0, {1: (3, 7, 40, 0), 2: (1, 63, 6, 10, 0, 0), 48: -1200}),
                                   FapFrame(1, {3: 5, 68: -2})])
    path = tmp_path / "a.fap"
    fap_file.write(seq, path)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("#") and lines[1] == "2.1 demo 25 2"
    mask = lines[2].split()
    assert len(mask) == 68 and [i + 1 for i, b in enumerate(mask) if b == "1"] == [1, 2, 48]
    assert lines[3].split() == ["0", "3", "7", "40", "0", "1", "63", "6", "10", "0", "0", "-1200"]
    assert lines[5].split() == ["1", "5", "-2"]
    assert fap_file.read(path) == seq


@pytest.mark.parametrize("text, message", [
    ("", "empty .fap"),
    ("2.0 x 25 0\n", "2:|1: the header"),
    ("2.1 x 25 1\n" + "0 " * 68 + "\n", "frames"),
    ("2.1 x 25 1\n" + "1 " + "0 " * 67 + "\n0 1 2\n", "needing 4 values"),
    ("2.1 x 25 1\n" + "2 " * 68 + "\n0\n", "each 0 or 1"),
    ("2.1 x 25 1\n" + "0 " * 47 + "1 " + "0 " * 20 + "\n0 abc\n", "integers only"),
    ("2.1 x -5 0\n", "frame rate must be positive"),
])
def test_bad_fap_files_are_refused_with_the_line(text, message):
    with pytest.raises(ShowFaceError) as info:
        fap_file.loads(text, source="b.fap")
    assert info.value.format().startswith("b.fap")
    assert any(part in info.value.format() for part in message.split("|"))


def test_head_moves_become_faps_48_to_50_in_angle_units():
    t = tl("<act><par><hdmv type='pitch' val='10' duration='2000'/><hdmv type='yaw' val='-20' duration='2000'/>"
           "<hdmv type='roll' val='5' duration='2000'/></par></act>")
    seq = timeline_to_faps(t, fps=10)
    mid = seq.frames[10].values
    assert mid[48] == round(10 * AU_PER_DEGREE) and mid[49] == round(-20 * AU_PER_DEGREE)
    assert mid[50] == round(5 * AU_PER_DEGREE)
    assert AU_PER_DEGREE == pytest.approx(math.pi / 180 / 1e-5)
    assert seq.frames[0].values[48] == 0 and set(mid) == {48, 49, 50}


def test_expressions_become_fap_2_with_the_two_strongest():
    t = tl("<act><par><expr type='smile' val='100' duration='2000'/><expr type='surprise' val='50' duration='2000'/>"
           "<expr type='fear' val='20' duration='2000'/></par></act>")
    value = timeline_to_faps(t, fps=10).frames[10].values[2]
    assert value == (1, 63, 6, 32, 0, 0)     # joy full, surprise half; fear is third


def test_fap_moves_become_themselves_and_the_frame_count_follows_fps():
    t = tl("<act><fap type='31' val='200' duration='1000'/></act>")
    seq = timeline_to_faps(t, fps=20)
    assert len(seq.frames) == 20 and seq.fps == 20
    assert seq.frames[10].values == {31: 200} and seq.frames[0].values == {31: 0}


def test_direct_fap_1_and_2_select_a_viseme_and_an_expression():
    t = tl("<act><par><fap type='1' val='7' duration='1000'/><fap type='2' val='3' duration='1000'/></par></act>")
    values = timeline_to_faps(t, fps=10).frames[5].values
    assert values[1] == (7, 0, 63, 0) and values[2] == (3, 63, 0, 0, 0, 0)


class TwoVisemes:
    """p b m for the first half, A: for the second."""

    def visemes(self, text, duration_ms, move):
        return [(1, 0.0, duration_ms / 2), (10, duration_ms / 2, duration_ms)]


def test_talk_becomes_fap_1_from_the_viseme_provider_blended_at_boundaries():
    t = tl("<act><talk duration='1000'>ma</talk><nop duration='200'/></act>")
    frames = timeline_to_faps(t, fps=100, visemes=TwoVisemes()).frames
    assert frames[20].values[1] == (1, 0, 63, 0)          # inside the first viseme
    assert frames[50].values[1] == (10, 1, 32, 0)         # on the boundary: an even mix
    assert frames[47].values[1][:2] == (1, 10) and 32 < frames[47].values[1][2] < 63
    assert frames[80].values[1] == (10, 0, 63, 0)
    assert frames[110].values[1] == (0, 0, 63, 0)         # silence after the talk


def test_estimated_visemes_cover_the_talk_and_follow_the_letters():
    segs = EstimatedVisemes().visemes("Bob, see?", 900.0, None)
    assert segs[0][0] == 1 and segs[0][1] == 0 and segs[-1][2] == pytest.approx(900.0)
    assert all(a[2] == pytest.approx(b[1]) for a, b in zip(segs, segs[1:]))
    assert 0 in [s[0] for s in segs]           # the comma is a pause
    assert 7 in [s[0] for s in segs]           # s


def test_fap_sequence_maps_back_to_face_states():
    t = tl("<act><par><talk duration='1000'>ma</talk><expr type='sadness' val='100' duration='1000'/>"
           "<hdmv type='yaw' val='12' duration='1000'/><fap type='5' val='40' duration='1000'/></par></act>")
    seq = fap_file.loads(fap_file.dumps(timeline_to_faps(t, fps=10, visemes=TwoVisemes())))
    state = faps_to_states(seq)[3]
    original = t.state(300)
    assert state.t_ms == 300
    assert state.head["yaw"] == pytest.approx(original.head["yaw"], abs=1e-4)
    assert state.expressions == {"sadness": pytest.approx(1.0)}
    assert state.faps == {5: pytest.approx(40)}
    assert state.visemes == {"m": pytest.approx(1.0)}      # MPEG-4 viseme 1 is the thesis's m
    boundary = faps_to_states(seq)[5].visemes
    assert set(boundary) == {"A", "m"} and sum(boundary.values()) == pytest.approx(1.0)


def test_demo_story_to_fap_file_and_back(tmp_path, story):
    t = fml.resolve(story("demo.fml"))
    path = tmp_path / "demo.fap"
    fap_file.write(timeline_to_faps(t, name="demo"), path)
    seq = fap_file.read(path)
    assert seq.name == "demo" and seq.fps == 25
    assert len(seq.frames) == len(t.frame_times())
    states = faps_to_states(seq)
    smiling = [s for s in states if s.expressions.get("smile", 0) > 0.5]
    assert smiling and all(s.t_ms < t.duration_ms for s in states)


fap_values = st.dictionaries(
    st.integers(1, 68), st.integers(-99999, 99999), max_size=8).flatmap(
    lambda d: st.fixed_dictionaries({
        n: (st.tuples(*[st.integers(0, 63)] * (4 if n == 1 else 6)) if n in (1, 2) else st.just(x))
        for n, x in d.items()}))


@settings(max_examples=60, deadline=None)
@given(st.lists(fap_values, max_size=6), st.sampled_from([25, 30, 29.97, 12.5]),
       st.from_regex(r"[A-Za-z0-9_-]{1,10}", fullmatch=True))
def test_generated_fap_sequences_round_trip(frames, fps, name):
    seq = FapSequence(name, fps, [FapFrame(i, v) for i, v in enumerate(frames)])
    assert fap_file.loads(fap_file.dumps(seq)) == seq

"""Fractional (NTSC) frame rates end to end: 29.97 and 23.976 are carried as the exact fractions
30000/1001 and 24000/1001 (core.speech.blocks.frame_rate), never truncated to 29 or 23."""
from __future__ import annotations

import math
from fractions import Fraction

import av
import numpy as np
import pytest

from core.cli import main
from core.render.clock import frame_time_ms
from core.render.export import render_to_file
from core.render.player import Player
from core.render.speech_track import UtteranceCache
from core.render.splitter import build_program
from core.speech.blocks import frame_count_ms

STORY = "fig3-7-static.fml"   # "Hello", a smile, twice: 4.5 s
NTSC = [(29.97, Fraction(30000, 1001)), (23.976, Fraction(24000, 1001))]


def _read(path):
    with av.open(str(path)) as c:
        v = c.streams.video[0]
        rate, n = v.average_rate, sum(1 for _ in c.decode(video=0))
        vsec = v.duration * v.time_base
    with av.open(str(path)) as c:
        sr = c.streams.audio[0].codec_context.sample_rate
        samples = sum(f.samples for f in c.decode(audio=0))
    return Fraction(rate), n, Fraction(vsec), samples, sr


@pytest.mark.parametrize("fps, exact", NTSC)
def test_ntsc_mp4_reads_back_at_the_exact_rate(assets, demo, tmp_path, fps, exact):
    out = tmp_path / "ntsc.mp4"
    res = render_to_file(assets / "stories" / STORY, demo, out, size=48, fps=fps)
    rate, n, vsec, samples, sr = _read(out)
    assert res.rate == exact and rate == exact          # not 29/1 or 30/1
    assert n == res.frames == math.ceil(Fraction(str(res.duration_ms)) * exact / 1000)
    assert n == frame_count_ms(res.duration_ms, exact)
    assert vsec == n / exact                            # frame i at i·1001/30000 s
    # the sound: every frame's block, padded to whole AAC frames of 1024 samples
    assert 0 <= samples - n * sr / exact < 1024


@pytest.mark.parametrize("fps, exact", NTSC + [(25, Fraction(25))])
def test_viseme_track_on_the_exact_frame_grid(demo, fps, exact):
    from core.fml import parse
    from core.speech.lipsync import track_for_utterance
    cache = UtteranceCache(demo.voice())
    text = "Good morning to you"
    program = build_program(parse(f"<fml><story><act><talk>{text}</talk></act></story></fml>"),
                            cache, fps=fps)
    sp = program.splitter
    assert sp.rate == program.track.rate == program.audio.rate == exact
    # the utterance's own viseme track at the exact rate: as many frames as the video
    utt = cache.get(text)
    track = track_for_utterance(utt, exact)
    assert track.n_frames == sp.frame_count == frame_count_ms(utt.duration_ms, exact)
    shown = [sp.state(sp.time_of(k)).visemes for k in range(sp.frame_count)]
    expected = [{v: w for v, w in track.frame(k).items() if v != "NULL"}
                for k in range(track.n_frames)]
    assert sum(bool(s) for s in shown) > sp.frame_count / 2
    for k, (s, e) in enumerate(zip(shown, expected)):
        assert s.keys() == e.keys(), k
        assert all(s[v] == pytest.approx(e[v]) for v in s), k
    # every frame's audio block, in order, is the track: sizes 735/736 at 22050 Hz, 29.97 fps
    sizes = {len(program.audio.block(k)) for k in range(sp.frame_count)}
    per = program.track.sample_rate / exact
    assert sizes <= {math.floor(per), math.ceil(per)}
    assert sum(len(program.audio.block(k)) for k in range(sp.frame_count)) == \
        sp.frame_count * program.track.sample_rate * exact.denominator // exact.numerator


def test_frame_times_exact_and_unchanged_at_whole_rates():
    ntsc = Fraction(30000, 1001)
    assert frame_time_ms(30000, ntsc) == 1001000.0       # no drift after 30000 frames
    assert frame_time_ms(1, ntsc) == pytest.approx(1001 / 30)
    for fps in (24, 25, 30, 60):
        k = np.arange(20000)
        assert [frame_time_ms(int(i), Fraction(fps)) for i in k] == list(k * 1000.0 / fps)


def test_wav_and_fap_at_2997(assets, demo, tmp_path):
    from core.fml.fap_file import read
    from core.speech.audio_io import read_wav
    story = assets / "stories" / STORY
    wav = render_to_file(story, demo, tmp_path / "a.wav", fps=29.97)
    fap = render_to_file(story, demo, tmp_path / "a.fap", fps=29.97)
    audio, sr = read_wav(tmp_path / "a.wav")
    assert wav.rate == Fraction(30000, 1001)
    assert len(audio) == wav.frames * sr * 1001 // 30000   # the frames' blocks, exactly
    seq = read(tmp_path / "a.fap")
    header = (tmp_path / "a.fap").read_text().splitlines()
    assert any(line.split()[:2] == ["2.1", seq.name] and line.split()[2] == "29.97"
               for line in header)
    assert seq.fps == pytest.approx(30000 / 1001, abs=1e-4)
    assert len(seq.frames) == fap.frames == frame_count_ms(fap.duration_ms, Fraction(30000, 1001))
    assert any(f.values.get(1, (0,))[0] != 0 for f in seq.frames)


def test_cli_accepts_2997_and_refuses_bad_rates(assets, tmp_path, capsys):
    story = str(assets / "stories" / STORY)
    out = tmp_path / "a.wav"
    assert main(["render", story, "-c", "demo", "-o", str(out), "--fps", "29.97"]) == 0
    assert "29.97 fps" in capsys.readouterr().err and out.is_file()
    for bad, words in (("0", "between 1 and 120"), ("500", "between 1 and 120"),
                       ("fast", "not a frame rate")):
        target = tmp_path / f"bad{bad}.mp4"
        assert main(["render", story, "-c", "demo", "-o", str(target), "--fps", bad]) == 2
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err and not target.exists()


def test_player_plays_on_the_ntsc_clock(demo):
    player = Player(demo, size=32, fps=29.97, sound=False)
    try:
        frames = []
        player.on_frame(frames.append)
        player.load("<fml><story><act><talk>Hi</talk></act></story></fml>")
        sp = player.program.splitter
        assert sp.rate == Fraction(30000, 1001)
        player.play()
        assert player.wait(120)
        assert player.error is None
        assert frames and frames[-1].index == sp.frame_count - 1
        for f in frames:
            assert f.t_ms == f.index * 1001 / 30
        last = player.frame_at(sp.frame_count - 1)
        assert last.t_ms == (sp.frame_count - 1) * 1001 / 30
    finally:
        player.close()

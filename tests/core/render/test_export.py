"""Whole stories to files, read back: frame count, duration and sound agree; bad input writes
nothing; cancel leaves nothing."""
from __future__ import annotations

import json

import numpy as np
import pytest

from core.cli import main
from core.errors import ShowFaceError
from core.render.export import Cancelled, render_to_file

STORIES = [("fig3-3-templates.fml", {}), ("fig3-6-decision.fml", {"user": "1"}),
           ("fig3-7-static.fml", {}), ("fig3-8-events.fml", {"quit": "1", "select": "2"}),
           ("demo.fml", {"mood": "0"})]


@pytest.mark.parametrize("name, events", STORIES)
def test_thesis_story_to_mp4_reads_back(assets, demo, mp4, tmp_path, name, events):
    out = tmp_path / "story.mp4"
    res = render_to_file(assets / "stories" / name, demo, out, size=96, events=events)
    assert res.pending is None
    frames, fps, vsec, audio, sr = mp4(out)
    assert fps == res.fps == 25
    assert len(frames) == res.frames
    assert frames[0].shape == (96, 96, 3)
    assert vsec == pytest.approx(res.frames / fps, abs=1e-6)
    assert res.duration_ms / 1000 == pytest.approx(vsec, abs=1 / fps)
    # AAC codes 1024-sample frames: the sound ends within one of them after the last frame
    assert 0 <= len(audio) - round(vsec * sr) < 1024
    assert float(np.abs(audio).max()) > 0.05        # someone speaks
    assert len({f.tobytes() for f in frames}) > 3   # and the face moves


def test_all_output_formats_by_suffix(assets, demo, tmp_path):
    story = assets / "stories" / "fig3-7-static.fml"
    res = {out: render_to_file(story, demo, tmp_path / out, size=64)
           for out in ("a.wav", "a.fap", "frames")}
    from core.fml.fap_file import read
    from core.speech.audio_io import read_wav
    pngs = sorted((tmp_path / "frames").glob("*.png"))
    fap = read(tmp_path / "a.fap")
    audio, sr = read_wav(tmp_path / "a.wav")
    # (each run speaks anew: eSpeak's length may differ by a few ms between runs)
    assert len(pngs) == res["frames"].frames > 10
    assert len(fap.frames) == res["a.fap"].frames and fap.fps == 25
    assert len(audio) == round(res["a.wav"].frames * sr / 25)
    assert any(f.values.get(1, (0,))[0] != 0 for f in fap.frames)   # visemes were written
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
    assert main(["render", str(story), "-c", "demo", "-o", str(tmp_path / "b.wav")]) == 0


def test_features_out_one_line_per_frame(assets, mp4, tmp_path):
    out, feats = tmp_path / "a.mp4", tmp_path / "f.jsonl"
    assert main(["render", str(assets / "stories" / "fig3-7-static.fml"), "-c", "demo", "-o",
                 str(out), "--size", "128", "--features-out", str(feats)]) == 0
    rows = [json.loads(line) for line in feats.read_text().splitlines()]
    frames = mp4(out)[0]
    assert [r["frame"] for r in rows] == list(range(len(frames)))
    assert rows[1]["t_ms"] == pytest.approx(40.0)
    xs = np.array(rows[0]["lines"]["HighLipTop"]["points"])[:, 0]
    assert 0 < xs.min() < xs.max() < 128            # output pixels, not the photo's


@pytest.mark.parametrize("args, words", [
    (["-c", "nobody"], "not found"),
    (["-c", "demo", "--event", "nope=1"], "declares no event"),
    (["-c", "demo", "--generator", "magic"], "unknown generator"),
    (["-c", "demo", "--event", "novalue"], "name=value"),
])
def test_bad_input_clear_error_nothing_written(assets, tmp_path, capsys, args, words):
    out = tmp_path / "out" / "a.mp4"
    code = main(["render", str(assets / "stories" / "fig3-6-decision.fml"), "-o", str(out), *args])
    err = capsys.readouterr().err
    assert code == 2 and words in err and "Traceback" not in err
    assert not out.exists()
    assert not any(p.is_file() for p in tmp_path.rglob("*"))


def test_bad_story_names_line(tmp_path, capsys):
    story = tmp_path / "bad.fml"
    story.write_text("<fml>\n<story><act><talk>hi</tlk></act></story></fml>\n")
    out = tmp_path / "a.mp4"
    assert main(["render", str(story), "-c", "demo", "-o", str(out)]) == 2
    assert f"{story}:2:" in capsys.readouterr().err
    assert not out.exists()


def test_cancel_leaves_nothing_and_keeps_old_file(assets, demo, tmp_path):
    out = tmp_path / "a.mp4"
    out.write_bytes(b"the old export")
    seen = []
    with pytest.raises(Cancelled):
        render_to_file(assets / "stories" / "fig3-7-static.fml", demo, out, size=64,
                       progress=seen.append, cancelled=lambda: len(seen) >= 5,
                       features_out=tmp_path / "f.jsonl")
    assert out.read_bytes() == b"the old export"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.mp4"]
    assert 0 < seen[-1] < 1 and seen == sorted(seen)


def test_failing_generator_leaves_nothing(assets, demo, tmp_path, monkeypatch):
    from core.render.generators.base import BaseGenerator
    calls = []

    def boom(self, state, shape=None):
        calls.append(1)
        if len(calls) > 3:
            raise RuntimeError("generator failed")
        return np.zeros(shape or (self.height, self.width, 3), np.uint8)
    monkeypatch.setattr(BaseGenerator, "render", boom)  # an MP4 export takes the I420 frames
    monkeypatch.setattr(BaseGenerator, "render_yuv",
                        lambda self, state: boom(self, state, (self.height * 3 // 2, self.width)))
    with pytest.raises(RuntimeError):
        render_to_file(assets / "stories" / "fig3-7-static.fml", demo, tmp_path / "a.mp4", size=64,
                       workers=1)
    assert list(tmp_path.iterdir()) == []


def test_story_from_text_and_stream(demo, tmp_path):
    import io
    text = "<fml><story><act><talk>Good morning</talk></act></story></fml>"
    a = render_to_file(text, demo, tmp_path / "a.wav", size=32)
    b = render_to_file(io.StringIO(text), demo, tmp_path / "b.wav", size=32)
    assert a.frames == b.frames > 5
    assert (tmp_path / "a.wav").stat().st_size == (tmp_path / "b.wav").stat().st_size


def test_unknown_suffix(demo, tmp_path):
    with pytest.raises(ShowFaceError, match="cannot write '.avi'"):
        render_to_file("<fml><story><act><talk>Hi</talk></act></story></fml>", demo,
                       tmp_path / "a.avi", size=32)


def test_story_from_stdin(monkeypatch, tmp_path, capsys):
    import io
    import sys
    monkeypatch.setattr(sys, "stdin", io.StringIO(
        "<fml><story><act><talk>From a pipe</talk></act></story></fml>"))
    out = tmp_path / "a.wav"
    assert main(["render", "-", "-c", "demo", "-o", str(out)]) == 0
    assert out.stat().st_size > 10000
    assert "frames" in capsys.readouterr().err


def test_morph_generator_renders_a_story(assets, demo, tmp_path, mp4):
    out = tmp_path / "m.mp4"
    res = render_to_file(assets / "stories" / "fig3-7-static.fml", demo, out, size=64,
                         generator="morph")
    frames = mp4(out)[0]
    assert len(frames) == res.frames and len({f.tobytes() for f in frames}) > 3


def test_broken_character_folder_writes_nothing(assets, tmp_path, capsys):
    import shutil
    folder = tmp_path / "broken"
    shutil.copytree(assets / "demo", folder)
    (folder / "features.json").write_text('{"format": "showface.features/1", "lines": {"Lip": {}}}')
    out = tmp_path / "out" / "a.mp4"
    code = main(["render", str(assets / "stories" / "fig3-7-static.fml"), "-c", str(folder),
                 "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "features.json" in err and "unknown feature line 'Lip'" in err
    assert not (tmp_path / "out").exists()

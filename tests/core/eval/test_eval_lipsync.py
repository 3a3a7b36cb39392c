"""`showface eval lipsync` on two held-out GRID clips with a voice from four others."""
from __future__ import annotations

import json

import numpy as np
import pytest

from core.cli import main
from core.eval.lipsync import choose_clips, lagged


@pytest.fixture(scope="module")
def lipsync_report(grid, tmp_path_factory):
    out = tmp_path_factory.mktemp("lipsync")
    assert main(["eval", "lipsync", str(grid), "-o", str(out), "--clips", "2", "--train", "4"]) == 0
    return out


def test_report_files(lipsync_report):
    for name in ("report.md", "report.json", "lipsync_mouth.png"):
        assert (lipsync_report / name).stat().st_size > 500, name
    md = (lipsync_report / "report.md").read_text()
    assert "GRID corpus" in md and "C-3" in md


def test_numbers_in_range(lipsync_report):
    r = json.loads((lipsync_report / "report.json").read_text())["lipsync"]
    assert len(r["clips"]) == 2 and len(r["train"]) == 4
    assert not set(r["test"]) & set(r["train"])          # the voice never heard the test clips
    for c in r["clips"]:
        assert c["frames"] == 75                          # 3 s at 25 fps, as the real video
        for track in ("rendered", "features"):
            assert -1.0 <= c[track]["r0"] <= 1.0
            assert abs(c[track]["lag"]) <= r["max_lag"]
        assert 0.0 < c["real_mean_opening_iod"] < 0.5
        assert 0.0 < c["rendered_mean_opening_iod"] < 0.5
        assert c["cepstral_diphone"] > 0 and c["cepstral_espeak"] > 0
    s = r["summary"]
    # the animated mouth follows the real one: timed by the speaker's own diphone voice and placed
    # where the real sentence is, it opens and closes with it
    assert s["correlation_at_lag"] > 0.3
    assert abs(s["lag_frames"]) <= 4


def test_lag_finds_a_known_shift():
    rng = np.random.default_rng(1)
    real = np.convolve(rng.random(80), np.ones(5) / 5, "same")
    late = np.concatenate([np.full(3, real[0]), real[:-3]])   # the same, 3 frames late
    got = lagged(real, late, 8)
    assert got["lag"] == 3 and got["r_at_lag"] > 0.99


def test_clip_choice_holds_out_the_test_clips(grid):
    test, train = choose_clips(grid, 3, None)
    assert len(test) == 3 and not set(test) & set(train) and len(train) == 17


def test_bad_video_dir_is_exit_2(tmp_path, capsys):
    assert main(["eval", "lipsync", str(tmp_path / "nope"), "-o", str(tmp_path / "r")]) == 2
    assert "GRID folder not found" in capsys.readouterr().err
    assert main(["eval", "lipsync", str(tmp_path), "-o", str(tmp_path / "r")]) == 2
    assert "no GRID clips" in capsys.readouterr().err

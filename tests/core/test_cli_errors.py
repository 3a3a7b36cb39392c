"""Outputs that cannot be written are bad input (exit 2 with the file's name), never a traceback."""
from __future__ import annotations

import subprocess
import sys

import pytest

from core.paths import ASSETS, PROJECT_ROOT

STORY = str(ASSETS / "stories" / "fig3-6-decision.fml")


def _run(*args):
    return subprocess.run([sys.executable, "-m", "core.cli", *args], capture_output=True,
                          text=True, cwd=PROJECT_ROOT, timeout=300)


@pytest.mark.parametrize("args, name", [
    (["render", STORY, "-c", "demo", "-o", "/proc/showface-test.mp4", "--size", "32"],
     "/proc/showface-test.mp4"),
    (["render", STORY, "-c", "demo", "-o", "{tmp}/out.wav", "--features-out", "/proc/f.jsonl",
      "--size", "32"], "/proc/f.jsonl"),
    (["fap", STORY, "-o", "{tmp}"], "{tmp}"),
])
def test_unwritable_outputs_exit_2_naming_the_file(tmp_path, args, name):
    result = _run(*[a.format(tmp=tmp_path) for a in args])
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert name.format(tmp=tmp_path) in result.stderr


def test_render_takes_events_with_a_time_like_timeline_does(tmp_path):
    out = tmp_path / "e.wav"
    result = _run("render", STORY, "-c", "demo", "-o", str(out), "--event", "user=0@200")
    assert result.returncode == 0, result.stderr
    assert "waits for event" not in result.stderr
    bad = _run("render", STORY, "-c", "demo", "-o", str(out), "--event", "user=0@-5")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr

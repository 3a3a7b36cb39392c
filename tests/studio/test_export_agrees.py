"""The studio's export, timeline and preview play the same speech as `showface render`.

eSpeak's length for a text shifts by a few ms with what the process synthesised before, so each
side runs in a fresh process, as a user runs them: the studio opened on the demo story (its
timeline speaks every talk first), then exported to WAV from the dialog."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import wave
from pathlib import Path

import pytest

from core.paths import ASSETS

DEMO = ASSETS / "stories" / "demo.fml"
STUDIO_EXPORT = r"""
import json, sys, time
from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QApplication
app = QApplication([])
from studio.main_window import MainWindow
window = MainWindow(QSettings(sys.argv[2], QSettings.Format.IniFormat), autosave_ms=3_600_000)
session = window.story.session
layout_ms = session.duration_ms                 # the timeline, laid out as the window opens
dialog = window.story.show_export()
dialog.choose("WAV sound", sys.argv[1])
dialog.start()
while dialog.outcome is None and dialog.error is None:
    app.processEvents()
    time.sleep(0.02)
result = dialog.outcome
print(json.dumps({"error": dialog.error, "frames": result and result.frames,
                  "export_ms": result and result.duration_ms, "layout_ms": layout_ms,
                  "player_ms": session.player.duration_ms, "button": dialog.cancel_button.text()}))
window.shutdown()
"""


def _fresh(args, **kw):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=240,
                          **kw)


@pytest.mark.skipif(not DEMO.is_file(), reason="no bundled demo story")
def test_studio_export_matches_showface_render(tmp_path):
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen"}
    studio = _fresh(["-c", STUDIO_EXPORT, str(tmp_path / "studio.wav"), str(tmp_path / "s.ini")],
                    env=env)
    assert studio.returncode == 0, studio.stderr
    got = json.loads(studio.stdout.strip().splitlines()[-1])
    assert got["error"] is None
    cli = _fresh(["-m", "core.cli", "render", str(DEMO), "-c", "demo", "-o",
                  str(tmp_path / "cli.wav")])
    assert cli.returncode == 0, cli.stderr
    cli_frames = int(re.search(r"(\d+) frames", cli.stderr).group(1))
    assert got["frames"] == cli_frames
    # the timeline, the preview's player and the export last the same
    assert got["export_ms"] == pytest.approx(got["layout_ms"], abs=0.01)
    assert got["player_ms"] == pytest.approx(got["export_ms"], abs=0.01)
    a, b = (wave.open(str(tmp_path / n)).getnframes() for n in ("studio.wav", "cli.wav"))
    assert a == b
    assert got["button"] == "Close"           # the export is over: nothing left to cancel

"""The speech under the talk blocks: every block's waveform is scaled to the loudest sample of
the story's track, found once per redraw (not once per talk block: the track is the whole
story's, so that was quadratic in a long story)."""
from __future__ import annotations

import numpy as np

import studio.timeline.scene as scene_module
from studio.timeline.waveform import track_peak, waveform_path


def test_the_tracks_peak_is_found_once_per_redraw(qtbot, window, monkeypatch):
    scene = window.story.timeline.scene
    calls = []
    monkeypatch.setattr(scene_module, "track_peak", lambda a: calls.append(len(a)) or track_peak(a))
    scene._dirty = True
    scene.flush()
    talks = [b for b in scene.layout.blocks if b.kind == "talk"]
    assert len(talks) >= 2 and len(calls) == 1


def test_a_given_peak_scales_the_strokes():
    audio = np.sin(np.linspace(0, 60, 16000)).astype(np.float32) * 0.5
    auto = waveform_path(audio, 16000, 0, 1000, 0, 100, 50, 40)
    given = waveform_path(audio, 16000, 0, 1000, 0, 100, 50, 40, peak=track_peak(audio))
    doubled = waveform_path(audio, 16000, 0, 1000, 0, 100, 50, 40, peak=1.0)
    assert auto.boundingRect() == given.boundingRect()
    assert doubled.boundingRect().height() < auto.boundingRect().height() * 0.55

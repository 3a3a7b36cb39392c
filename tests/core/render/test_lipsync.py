"""Lip-sync measured on the output, not assumed: the mouth opening written by --features-out
against the energy of the sound decoded from the MP4."""
from __future__ import annotations

import numpy as np
import pytest

from core.cli import main
from core.render.sync_measure import cross_correlation, energy_track, mouth_track, sync_lag

STORY = """<fml><story><act>
<talk>Papa bought a map. Mama ate a banana, and Bob made a pop.</talk>
<nop duration="300"/>
<talk>Pam, Bob, pop a map.</talk>
</act></story></fml>"""


@pytest.mark.parametrize("rate", [[], ["--fps", "29.97"]], ids=["25", "29.97"])
def test_mouth_opening_follows_the_sound_within_one_frame(tmp_path, mp4, rate):
    story, out, feats = tmp_path / "s.fml", tmp_path / "s.mp4", tmp_path / "f.jsonl"
    story.write_text(STORY)
    assert main(["render", str(story), "-c", "demo", "-o", str(out), "--size", "128",
                 "--features-out", str(feats), *rate]) == 0
    frames, fps, _, audio, sr = mp4(out)
    assert fps == pytest.approx(30000 / 1001 if rate else 25)
    mouth = mouth_track(feats)
    energy = energy_track(audio, sr, fps, len(frames))   # 29.97002997 -> exactly 30000/1001
    assert len(mouth) == len(frames)
    lag, r = sync_lag(mouth, energy)
    cc = cross_correlation(mouth, energy)
    assert abs(lag) <= 1, cc
    assert r > 0.3, cc                       # the mouth really follows the sound
    assert r > cc[5] and r > cc[-5]          # and it is a peak, not a trend
    # silence closes the mouth: the quietest frames are not the most open ones
    quiet = energy <= np.percentile(energy, 20)
    loud = energy > np.percentile(energy, 80)
    assert mouth[loud].mean() > mouth[quiet].mean()

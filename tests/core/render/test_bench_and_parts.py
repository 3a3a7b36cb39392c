"""The benchmark runs and reports its numbers; generators are found by name; eq. 5.1 blocks."""
from __future__ import annotations

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.fml.state import FaceState
from core.render.audio_kernel import TrackAudioKernel, block_bounds
from core.render.generators import available, generator_class, make_generator


def test_bench_render_quick_reports_every_size():
    from core.bench.render import SIZES, run
    result = run(quick=True)
    for size in SIZES:
        assert result[f"{size}_x_realtime"] > 0
        assert result[f"{size}_encode_only_x_realtime"] > 0
    assert isinstance(result["goal_512_met"], bool)


def test_generators_by_name_and_entry_point(demo):
    names = available()
    assert {"fix", "morph"} <= set(names)
    from importlib import metadata
    eps = {ep.name for ep in metadata.entry_points(group="showface.generators")}
    assert {"fix", "morph"} <= eps, "pip install -e . registers the entry points"
    for name in ("fix", "morph"):
        gen = make_generator(name, demo, 64)
        assert gen.name == name and (gen.width, gen.height) == (64, 64)
        still = gen.render(FaceState(0.0))
        open_mouth = gen.render(FaceState(0.0, {"A": 1.0}))
        assert still.shape == (64, 64, 3) and still.dtype == np.uint8
        assert np.abs(open_mouth.astype(int) - still).sum() > 0
    with pytest.raises(ShowFaceError, match="unknown generator 'nope'.*fix"):
        generator_class("nope")


def test_fix_moves_the_right_features(demo):
    gen = make_generator("fix", demo, 256)
    base = gen.target_features(FaceState(0.0))
    opened = gen.target_features(FaceState(0.0, {"A": 1.0}))
    smiling = gen.target_features(FaceState(0.0, {}, {"smile": 1.0}))
    turned = gen.target_features(FaceState(0.0, {}, {}, {"yaw": 20.0}))
    low = lambda f: f.lines["LowLipBottom"].points[:, 1].max()
    assert low(opened) > low(base) + 1                 # the jaw drops
    corners = lambda f: f.lines["HighLipTop"].points[[0, -1], 1].mean()
    assert corners(smiling) < corners(base)            # the mouth corners go up
    nose = lambda f: f.lines["Nose"].points[:, 0].mean()
    assert nose(turned) > nose(base) + 1               # + yaw: towards the subject's left


def test_audio_blocks_carry_the_rounding_forward():
    audio = np.arange(22050, dtype=np.float32)
    k = TrackAudioKernel(audio, 22050, 24)             # 918.75 samples a frame
    sizes = [len(k.block(i)) for i in range(24)]
    assert set(sizes) == {918, 919} and sum(sizes) == 22050
    assert block_bounds(24, 24, 22050)[0] == 22050
    assert np.array_equal(np.concatenate([k.block(i) for i in range(24)]), audio)


def test_second_photo_fills_what_a_turn_stretches(demo, with_profile):
    """A character with a profile photo: where the turned base is stretched, the second photo
    shows (here a colour-shifted copy of the base, to see which one is used)."""
    one, two = demo, with_profile
    turned = FaceState(0.0, {}, {}, {"yaw": 30.0})
    a = make_generator("fix", one, 128).render(turned).astype(int)
    b = make_generator("fix", two, 128).render(turned).astype(int)
    changed = np.abs(b - a).sum(-1) > 30
    assert 0 < changed.mean() < 0.2          # some pixels, not the whole frame
    assert (b - a)[changed].mean() > 0       # and they come from the brighter second photo
    still = FaceState(0.0)
    assert np.abs(make_generator("fix", two, 128).render(still).astype(int)
                  - make_generator("fix", one, 128).render(still)).max() < 40

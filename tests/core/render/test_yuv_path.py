"""The MP4 path's shortcuts give the same frames: I420 composed from the warped region equals
converting the full RGB frame, the frame cache stays within its byte budget, and an MP4 of a
story decodes to the frames the player shows."""
from __future__ import annotations

import av
import numpy as np
import pytest

from core.fml import parse
from core.render.export import run_sinks
from core.render.generators import make_generator
from core.render.generators.base import FrameCache, to_i420
from core.render.mixer import StreamMixer
from core.render.sinks.mp4 import Mp4Sink
from core.render.speech_track import UtteranceCache
from core.render.splitter import build_program

STORY = """<fml><story><act><par><talk>Hello there, look at me.</talk>
<expr type="smile" val="70" duration="1200"/><hdmv type="yaw" val="12" duration="1500"/>
</par></act></story></fml>"""


@pytest.fixture(scope="module")
def program(demo):
    return build_program(parse(STORY), UtteranceCache(demo.voice()))


@pytest.mark.parametrize("size", [96, 130])
def test_i420_from_region_equals_converting_the_frame(demo, program, size):
    sp = program.splitter
    states = [sp.state(sp.time_of(i)) for i in range(0, program.frame_count, 6)]
    direct, via_rgb = make_generator("fix", demo, size), make_generator("fix", demo, size)
    changed = 0
    for st in states:
        yuv = direct.render_yuv(st)
        assert yuv.shape == (direct.height * 3 // 2, direct.width)
        assert np.array_equal(yuv, to_i420(via_rgb.render(st)))
        changed += not np.array_equal(yuv, direct.model._base_yuv)
    assert changed >= len(states) // 2  # the face really moved in these frames


def test_frame_cache_keeps_to_its_byte_budget():
    cache = FrameCache(max_items=100, max_bytes=3000)
    for k in range(10):
        cache.put(k, np.zeros(1000, np.uint8))
    assert len(cache) == 3
    assert cache.get(9) is not None and cache.get(6) is None
    cache.get(7)                       # recently used: kept over 8
    cache.put(10, np.zeros(1000, np.uint8))
    assert cache.get(7) is not None and cache.get(8) is None


def test_mp4_only_mixer_skips_rgb_and_the_video_matches_the_player(demo, program, mp4,
                                                                  tmp_path):
    gen = make_generator("fix", demo, 96)
    frames = list(StreamMixer(program, gen, yuv=True, rgb=False).frames(0, 4))
    assert all(f.image is None and f.yuv is not None for f in frames)
    out = tmp_path / "a.mp4"
    run_sinks(program, gen, [Mp4Sink(out)])
    decoded = mp4(out)[0]
    assert len(decoded) == program.frame_count
    sp = program.splitter
    fresh = make_generator("fix", demo, 96)    # RGB frames as the player draws them
    for i in (0, program.frame_count // 2, program.frame_count - 1):
        want = fresh.render(sp.state(sp.time_of(i))).astype(int)
        assert np.abs(decoded[i].astype(int) - want).mean() < 4   # H.264 at crf 20


def test_lossless_mp4_holds_every_frame_exactly(demo, program, tmp_path):
    """The sink refills one VideoFrame for each new picture: at crf 0 (lossless) every decoded
    frame must be exactly its own I420 picture, not a neighbour's."""
    gen = make_generator("fix", demo, 96)
    out = tmp_path / "lossless.mp4"
    run_sinks(program, gen, [Mp4Sink(out, crf=0)])
    with av.open(str(out)) as c:
        decoded = [f.to_ndarray(format="yuv420p") for f in c.decode(video=0)]
    sp = program.splitter
    want = [gen.render_yuv(sp.state(sp.time_of(i))) for i in range(program.frame_count)]
    assert len(decoded) == len(want)
    assert sum(not np.array_equal(a, b) for a, b in zip(want, want[1:])) > 10  # frames change
    assert all(np.array_equal(d, w) for d, w in zip(decoded, want))

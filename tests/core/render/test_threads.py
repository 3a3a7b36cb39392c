"""Render threads: OpenCV goes single-threaded while renders run and comes back after the last
one, and the frames do not depend on how many workers draw them."""
from __future__ import annotations

import cv2
import numpy as np

from core.fml import parse
from core.render.generators import make_generator
from core.render.mixer import StreamMixer
from core.render.speech_track import UtteranceCache
from core.render.splitter import build_program
from core.render.threads import single_threaded_kernels

# the story of test_yuv_path: no new text for eSpeak (a later test's talk timing was seen to
# shift by a sample after other texts, which moved its frame count)
STORY = """<fml><story><act><par><talk>Hello there, look at me.</talk>
<expr type="smile" val="70" duration="1200"/><hdmv type="yaw" val="12" duration="1500"/>
</par></act></story></fml>"""


def test_nested_renders_restore_opencv_threads_after_the_last():
    before = cv2.getNumThreads()
    cv2.setNumThreads(2)
    try:
        with single_threaded_kernels():
            assert cv2.getNumThreads() == 1
            with single_threaded_kernels():
                assert cv2.getNumThreads() == 1
            assert cv2.getNumThreads() == 1   # the outer render still runs
        assert cv2.getNumThreads() == 2
    finally:
        cv2.setNumThreads(before)


def test_frames_do_not_depend_on_the_workers(demo):
    program = build_program(parse(STORY), UtteranceCache(demo.voice()))
    runs = []
    for workers in (0, 1, 3):
        gen = make_generator("fix", demo, 64)
        runs.append([f.yuv for f in StreamMixer(program, gen, workers=workers, yuv=True,
                                                rgb=False).frames()])
    assert len(runs[0]) == program.frame_count
    for other in runs[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(runs[0], other))

"""The mixer: frames and audio blocks in step, produced ahead on worker threads.

Frames are a pure function of time, so workers render them in any order; a bounded window of
futures keeps at most `ahead` frames in flight and they are handed on in order. The workers
draw while the caller's thread muxes (x264 encodes on threads of its own, out of the GIL); see
core.render.threads for how many workers, and why OpenCV and BLAS run single-threaded in them.
"""
from __future__ import annotations

import os
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Iterator

from core.render.protocols import MixedFrame
from core.render.splitter import Program
from core.render.threads import export_workers, single_threaded_kernels


def default_workers() -> int:
    return max(1, min(4, (os.cpu_count() or 2)))


class StreamMixer:
    def __init__(self, program: Program, generator, *, workers: int | None = None, ahead: int = 8,
                 yuv: bool = False, rgb: bool = True):
        self.program = program
        self.generator = generator
        self.yuv = yuv  # also give each frame as I420 (converted on the workers, for H.264)
        self.rgb = rgb  # False: `image` is None (an MP4-only export needs only the I420 frame)
        # render threads beside the caller's (which muxes); 0: render on the caller's thread
        self.workers = export_workers() if workers is None else max(0, int(workers))
        self.ahead = max(1, ahead)

    def make(self, index: int) -> MixedFrame:
        sp = self.program.splitter
        t = sp.time_of(index)
        state = sp.state(t)
        return MixedFrame(index, t, state, self.generator.render(state) if self.rgb else None,
                          self.program.audio.block(index),
                          self.generator.render_yuv(state) if self.yuv else None)

    def frames(self, start: int = 0, stop: int | None = None,
               cancelled: Callable[[], bool] | None = None) -> Iterator[MixedFrame]:
        stop = self.program.frame_count if stop is None else stop
        if self.workers == 0:
            for i in range(start, stop):
                if cancelled and cancelled():
                    return
                yield self.make(i)
            return
        with single_threaded_kernels(), \
                ThreadPoolExecutor(self.workers, thread_name_prefix="showface-frame") as pool:
            window: deque = deque()
            nxt = start
            try:
                while nxt < stop or window:
                    while nxt < stop and len(window) < self.ahead:
                        window.append(pool.submit(self.make, nxt))
                        nxt += 1
                    if cancelled and cancelled():
                        return
                    yield window.popleft().result()
            finally:
                for fut in window:
                    fut.cancel()

"""MP4 export with PyAV: H.264 video (yuv420p) and AAC sound, muxed in step.

Audio frames carry their sample position as pts, so the sound lines up with the frames however
the AAC encoder regroups samples (it takes 1024 at a time; PyAV buffers the rest).
"""
from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np

from core.render.generators.base import i420_planes
from core.render.protocols import MixedFrame
from core.render.sinks.filesink import AtomicFileSink
from core.speech.blocks import frame_rate


class Mp4Sink(AtomicFileSink):
    wants_yuv = True  # the mixer converts frames to I420 on its workers, off this thread
    needs_rgb = False  # ... and then need not make the RGB frame at all

    def __init__(self, path: str | Path, *, preset: str = "ultrafast", crf: int = 20,
                 audio_bitrate: int = 96000):
        super().__init__(path)
        self.preset, self.crf, self.audio_bitrate = preset, crf, audio_bitrate
        self.container = None
        self._vf = self._planes = self._last = None

    def open(self, width: int, height: int, fps, sample_rate: int) -> None:
        import av  # noqa: PLC0415 - FFmpeg loads only when a video is written
        rate = frame_rate(fps)  # exact: 30000/1001 at 29.97, so frame i is at i·1001/30000 s
        tmp = self._begin()
        self.container = av.open(str(tmp), mode="w", format="mp4")
        v = self.container.add_stream("libx264", rate=rate)
        v.width, v.height, v.pix_fmt = width, height, "yuv420p"
        v.time_base = 1 / rate
        v.options = {"preset": self.preset, "crf": str(self.crf)}
        v.thread_type = "AUTO"
        a = self.container.add_stream("aac", rate=int(sample_rate))
        a.layout = "mono"
        a.bit_rate = self.audio_bitrate
        a.options = {"aac_coder": "fast"}  # 4x faster than the default search, fine for speech
        self.video, self.audio = v, a
        self.sample_rate = int(sample_rate)
        self._samples = 0
        self._av = av

    def write(self, frame: MixedFrame) -> None:
        av = self._av
        if frame.yuv is not None:
            vf = self._i420_frame(frame.yuv)
        else:
            vf = av.VideoFrame.from_ndarray(np.ascontiguousarray(frame.image), format="rgb24")
        vf.pts = frame.index
        self.container.mux(self.video.encode(vf))
        if len(frame.block):
            af = av.AudioFrame.from_ndarray(frame.block.astype(np.float32)[None, :], format="fltp",
                                            layout="mono")
            af.sample_rate = self.sample_rate
            af.pts = self._samples
            af.time_base = Fraction(1, self.sample_rate)
            self._samples += len(frame.block)
            self.container.mux(self.audio.encode(af))

    def _i420_frame(self, yuv: np.ndarray):
        """One VideoFrame, refilled for every new picture: libx264 copies the picture into its
        own frames when it is encoded, so the buffer is free again by the next frame. Copying
        with numpy into the plane buffers beats from_ndarray's allocation and row loop, which
        runs on this (the muxing) thread, the pipeline's busiest."""
        if yuv is self._last:  # a repeated (cached) frame: the buffer holds it already
            return self._vf
        if self._vf is None:
            h, w = yuv.shape[0] * 2 // 3, yuv.shape[1]
            self._vf = self._av.VideoFrame(w, h, "yuv420p")
            self._planes = [np.frombuffer(p, np.uint8).reshape(p.height, p.line_size)[:, :p.width]
                            for p in self._vf.planes]
        for dst, src in zip(self._planes, i420_planes(yuv)):
            np.copyto(dst, src)
        self._last = yuv
        return self._vf

    def close(self) -> None:
        # AAC codes 1024 samples at a time; the encoder drops a last partial frame, so pad it
        # with silence (the sound then ends at most 1023 samples after the last video frame)
        rest = -self._samples % 1024
        if rest:
            av = self._av
            af = av.AudioFrame.from_ndarray(np.zeros((1, rest), np.float32), format="fltp",
                                            layout="mono")
            af.sample_rate, af.pts = self.sample_rate, self._samples
            af.time_base = Fraction(1, self.sample_rate)
            self.container.mux(self.audio.encode(af))
        self.container.mux(self.video.encode(None))
        self.container.mux(self.audio.encode(None))
        self.container.close()
        self.container = None
        self._commit()

    def abort(self) -> None:
        if self.container is not None:
            try:
                self.container.close()
            except Exception:  # a broken stream: the file is thrown away anyway
                pass
            self.container = None
        super().abort()

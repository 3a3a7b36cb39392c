"""Still frames for scrubbing, napari-slicer style: an immutable request (time, story revision,
event count) goes to a one-worker executor; a newer request cancels an older one still
waiting; results carry their request id and stale ones are dropped. `force_sync()` for tests,
`shutdown()` waits for the worker."""
from __future__ import annotations

import itertools
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from PySide6.QtCore import QObject, Signal


@dataclass(frozen=True)
class FrameRequest:
    id: int
    t_ms: float
    revision: int


@dataclass(frozen=True)
class FrameResult:
    id: int
    t_ms: float
    image: np.ndarray
    seconds: float          # time spent rendering it


def render(player, request: FrameRequest) -> FrameResult:
    t0 = time.perf_counter()
    image = player.render_frame(request.t_ms)
    return FrameResult(request.id, request.t_ms, image, time.perf_counter() - t0)


class PreviewSlicer(QObject):
    ready = Signal(object)       # FrameResult, on the GUI thread, only the newest
    failed = Signal(str)
    _arrived = Signal(object)

    def __init__(self, player_source, parent: QObject | None = None):
        super().__init__(parent)
        self._player = player_source           # a callable giving the current Player
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="showface-preview")
        self._ids = itertools.count(1)
        self._latest = 0
        self._delivered = 0
        self._future: Future | None = None
        self.latencies: list[float] = []        # request -> shown, seconds
        self._asked: dict[int, float] = {}
        self._arrived.connect(self._deliver)

    def request(self, t_ms: float, revision: int = 0) -> int:
        req = FrameRequest(next(self._ids), float(t_ms), revision)
        self._latest = req.id
        self._asked[req.id] = time.perf_counter()
        if self._future is not None:
            self._future.cancel()              # succeeds only if it has not started
        future = self._pool.submit(render, self._player(), req)
        future.add_done_callback(self._done)
        self._future = future
        return req.id

    def _done(self, future: Future) -> None:     # on the worker thread
        if future.cancelled():
            return
        if future.exception() is not None:
            self.failed.emit(str(future.exception()))
            return
        self._arrived.emit(future.result())

    def _deliver(self, result: FrameResult) -> None:
        if result.id != self._latest or result.id <= self._delivered:
            return
        self._delivered = result.id
        asked = self._asked.pop(result.id, None)
        self._asked = {k: v for k, v in self._asked.items() if k > result.id}
        if asked is not None:
            self.latencies.append(time.perf_counter() - asked)
        self.ready.emit(result)

    def force_sync(self) -> FrameResult | None:
        """Wait for the newest request and deliver it now."""
        if self._future is None:
            return None
        try:
            result = self._future.result()
        except Exception:  # noqa: BLE001 - reported through failed
            return None
        self._deliver(result)
        return result

    def shutdown(self) -> None:
        if self._future is not None:
            self._future.cancel()
        self._pool.shutdown(wait=True, cancel_futures=True)

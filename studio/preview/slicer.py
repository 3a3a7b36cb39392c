"""Still frames for scrubbing: an immutable request (time, story revision) through the newest-
only worker (studio.newest_worker), which drops stale results."""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from PySide6.QtCore import QObject

from studio.newest_worker import NewestOnlyWorker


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


class PreviewSlicer(NewestOnlyWorker):
    """ready(FrameResult) for the newest requested time only."""

    def __init__(self, player_source, parent: QObject | None = None):
        super().__init__("showface-preview", parent)
        self._player = player_source           # a callable giving the current Player
        self.latencies: list[float] = []        # request -> shown, seconds
        self._asked: dict[int, float] = {}

    def request(self, t_ms: float, revision: int = 0) -> int:
        req = FrameRequest(self._new_id(), float(t_ms), revision)
        self._asked[req.id] = time.perf_counter()
        return self._submit(req.id, render, self._player(), req)

    def _on_delivered(self, result: FrameResult) -> None:
        asked = self._asked.pop(result.id, None)
        self._asked = {k: v for k, v in self._asked.items() if k > result.id}
        if asked is not None:
            self.latencies.append(time.perf_counter() - asked)

    def force_sync(self) -> FrameResult | None:
        """Wait for the newest request and deliver it now (None if it failed)."""
        try:
            return super().force_sync()
        except Exception:  # noqa: BLE001 - reported through failed
            return None

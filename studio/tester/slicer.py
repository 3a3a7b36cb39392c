"""The FTF tester's live transform, napari-slicer style.

An immutable request (base photo, its features, FTFs with amounts) built on the GUI thread goes
to a one-worker executor; a newer request cancels an older one still waiting; results carry
their request id and stale ones are dropped. `force_sync()` for tests, `shutdown()` waits.
"""
from __future__ import annotations

import itertools
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from PySide6.QtCore import QObject, Signal

from core.face import ftf as ftf_module
from core.face.features import FaceFeatures
from core.face.warp import FixWarper


@dataclass(frozen=True)
class TransformRequest:
    id: int
    base_key: tuple            # identifies the base photo and the version of its features
    image: np.ndarray
    features: FaceFeatures
    terms: tuple               # ((ftf, amount), ...)


@dataclass(frozen=True)
class TransformResult:
    id: int
    image: np.ndarray
    features: FaceFeatures


def transform(request: TransformRequest, warpers: dict) -> TransformResult:
    """Apply the FTFs to the base features (eq. 4.10-4.12) and warp the base photo to them."""
    warper = warpers.get(request.base_key)
    if warper is None:
        warpers.clear()  # one base at a time: its precomputed weights are large
        warper = warpers[request.base_key] = FixWarper(request.image, request.features)
    heads = [(f, a) for f, a in request.terms if f.state.startswith("head:") and a != 0]
    mix = [(f, a) for f, a in request.terms if not f.state.startswith("head:")]
    target = ftf_module.apply_mix(request.features, mix, heads[0] if heads else None)
    return TransformResult(request.id, warper.warp(target), target)


class FtfSlicer(QObject):
    ready = Signal(object)  # TransformResult, on the GUI thread, only the newest
    failed = Signal(str)

    def __init__(self, parent: QObject | None = None):
        super().__init__(parent)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="showface-ftf")
        self._ids = itertools.count(1)
        self._latest = 0
        self._delivered = 0
        self._future: Future | None = None
        self._warpers: dict = {}  # touched only on the worker
        self._arrived.connect(self._deliver)

    _arrived = Signal(object)

    def request(self, base_key: tuple, image: np.ndarray, features: FaceFeatures, terms) -> int:
        req = TransformRequest(next(self._ids), base_key, image, features.copy(), tuple(terms))
        self._latest = req.id
        if self._future is not None:
            self._future.cancel()  # only succeeds if it has not started: then it never runs
        future = self._pool.submit(transform, req, self._warpers)
        future.add_done_callback(self._done)
        self._future = future
        return req.id

    def _done(self, future: Future) -> None:  # on the worker thread
        if future.cancelled():
            return
        if future.exception() is not None:
            self.failed.emit(str(future.exception()))
            return
        self._arrived.emit(future.result())

    def _deliver(self, result: TransformResult) -> None:
        if result.id != self._latest or result.id <= self._delivered:
            return  # stale, or already handed over by force_sync
        self._delivered = result.id
        self.ready.emit(result)

    def force_sync(self) -> None:
        """Wait for the newest request and deliver its result now (tests, screenshots)."""
        if self._future is not None:
            result = self._future.result()
            self._deliver(result)

    def shutdown(self) -> None:
        if self._future is not None:
            self._future.cancel()
        self._pool.shutdown(wait=True, cancel_futures=True)

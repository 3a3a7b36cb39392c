"""napari's slicer idiom, once: immutable requests go to a one-worker executor; a newer request
cancels an older one still waiting; results carry their request id and arrive on the GUI thread,
where stale ones are dropped. `force_sync()` for tests and screenshots, `shutdown()` waits."""
from __future__ import annotations

import itertools
from concurrent.futures import Future, ThreadPoolExecutor

from PySide6.QtCore import QObject, Signal


class NewestOnlyWorker(QObject):
    ready = Signal(object)      # the newest result (it has an `id`), on the GUI thread
    failed = Signal(str)
    _arrived = Signal(object)

    def __init__(self, thread_name: str, parent: QObject | None = None):
        super().__init__(parent)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix=thread_name)
        self._ids = itertools.count(1)
        self._latest = 0
        self._delivered = 0
        self._future: Future | None = None
        self._arrived.connect(self._deliver)

    def _new_id(self) -> int:
        return next(self._ids)

    def _submit(self, request_id: int, fn, *args) -> int:
        self._latest = request_id
        if self._future is not None:
            self._future.cancel()   # succeeds only if it has not started: then it never runs
        future = self._pool.submit(fn, *args)
        future.add_done_callback(self._done)
        self._future = future
        return request_id

    def _done(self, future: Future) -> None:    # on the worker thread
        if future.cancelled():
            return
        if future.exception() is not None:
            self.failed.emit(str(future.exception()))
            return
        self._arrived.emit(future.result())

    def _deliver(self, result) -> None:
        if result.id != self._latest or result.id <= self._delivered:
            return   # stale, or already handed over by force_sync
        self._delivered = result.id
        self._on_delivered(result)
        self.ready.emit(result)

    def _on_delivered(self, result) -> None:
        """A hook for subclasses (e.g. to measure latency)."""

    def force_sync(self):
        """Wait for the newest request and deliver its result now; returns it (or None)."""
        if self._future is None:
            return None
        result = self._future.result()
        self._deliver(result)
        return result

    def shutdown(self) -> None:
        if self._future is not None:
            self._future.cancel()
        self._pool.shutdown(wait=True, cancel_futures=True)

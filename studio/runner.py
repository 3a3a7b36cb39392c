"""Long work off the GUI thread: one worker, a progress bar and a cancel button (Orange's idiom).

A task is a core function taking `progress(fraction)` and `cancelled() -> bool` keywords. Its
result comes back on the GUI thread through `on_done`; a worker never changes the document.
"""
from __future__ import annotations

import itertools
import threading
import traceback
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

from PySide6.QtCore import QObject, Signal
from PySide6.QtWidgets import QHBoxLayout, QLabel, QProgressBar, QPushButton, QWidget

from core.errors import ShowFaceError


class TaskRunner(QObject):
    started = Signal(int, str)        # task id, label
    progressed = Signal(int, float)   # task id, fraction 0..1
    finished = Signal(int, object)    # task id, result (also for a failure: see failed)
    failed = Signal(int, str)         # task id, message
    idle = Signal()

    def __init__(self, parent: QObject | None = None):
        super().__init__(parent)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="showface-task")
        self._ids = itertools.count(1)
        self._tasks: dict[int, tuple[threading.Event, Callable | None, Callable | None, str]] = {}
        self.finished.connect(self._deliver)
        self.failed.connect(self._deliver_error)

    @property
    def busy(self) -> bool:
        return bool(self._tasks)

    def run(self, label: str, fn: Callable, *args, on_done: Callable | None = None,
            on_error: Callable | None = None, **kwargs) -> int:
        task_id = next(self._ids)
        stop = threading.Event()
        self._tasks[task_id] = (stop, on_done, on_error, label)
        self.started.emit(task_id, label)

        def work():
            try:
                result = fn(*args, progress=lambda f: self.progressed.emit(task_id, float(f)),
                            cancelled=stop.is_set, **kwargs)
            except ShowFaceError as exc:
                self.failed.emit(task_id, str(exc))
            except Exception:  # a bug: show it rather than lose it on a worker thread
                self.failed.emit(task_id, f"{label} failed:\n{traceback.format_exc(limit=4)}")
            else:
                self.finished.emit(task_id, result)

        self._pool.submit(work)
        return task_id

    def cancel(self, task_id: int | None = None) -> None:
        for tid, (stop, *_rest) in list(self._tasks.items()):
            if task_id is None or tid == task_id:
                stop.set()

    def _pop(self, task_id: int):
        entry = self._tasks.pop(task_id, None)
        if not self._tasks:
            self.idle.emit()
        return entry

    def _deliver(self, task_id: int, result) -> None:
        entry = self._pop(task_id)
        if entry is None:
            return
        stop, on_done, _on_error, _label = entry
        if not stop.is_set() and on_done is not None:
            on_done(result)

    def _deliver_error(self, task_id: int, message: str) -> None:
        entry = self._pop(task_id)
        if entry is not None and entry[2] is not None and not entry[0].is_set():
            entry[2](message)

    def shutdown(self) -> None:
        """Cancel everything and wait for the worker to end."""
        self.cancel()
        self._pool.shutdown(wait=True, cancel_futures=True)


class TaskProgress(QWidget):
    """A status-bar widget: what runs, how far, and a cancel button; hidden when idle."""

    def __init__(self, runner: TaskRunner, parent: QWidget | None = None):
        super().__init__(parent)
        self.runner = runner
        self.label = QLabel()
        self.bar = QProgressBar()
        self.bar.setRange(0, 1000)
        self.bar.setMaximumWidth(200)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.clicked.connect(lambda: runner.cancel())
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        for w in (self.label, self.bar, self.cancel_button):
            layout.addWidget(w)
        runner.started.connect(self._started)
        runner.progressed.connect(lambda _id, f: self.bar.setValue(int(f * 1000)))
        runner.idle.connect(self.hide)
        self.hide()

    def _started(self, _task_id: int, label: str) -> None:
        self.label.setText(label)
        self.bar.setValue(0)
        self.show()

"""Progress and cancelling for the long evaluation loops (the Orange idiom of core.render.export).

`progress(fraction)` is called with a fraction in [0, 1]; `cancelled()` returning True stops the
run at the next step with `EvalCancelled`; `note(text)` (optional) hears what each step did, for a
status line. Any of them may be None.
"""
from __future__ import annotations

from typing import Callable

from core.errors import ShowFaceError

Progress = Callable[[float], None]
Note = Callable[[str], None]
Cancelled = Callable[[], bool]


class EvalCancelled(ShowFaceError):
    def __init__(self) -> None:
        super().__init__("evaluation cancelled; no report was written")


class Steps:
    """Counts the steps of one run and reports them."""

    def __init__(self, total: int, progress: Progress | None = None,
                 cancelled: Cancelled | None = None, note: Note | None = None):
        self.total = max(1, int(total))
        self.done = 0
        self.progress, self.cancelled, self.note = progress, cancelled, note

    def check(self) -> None:
        if self.cancelled is not None and self.cancelled():
            raise EvalCancelled()

    def step(self, stage: str = "", n: int = 1) -> None:
        """One step done (checks for a cancel first)."""
        self.check()
        self.done = min(self.total, self.done + n)
        if self.note is not None and stage:
            self.note(stage)
        if self.progress is not None:
            self.progress(self.done / self.total)


def scaled(progress: Progress | None, lo: float, hi: float) -> Progress | None:
    """A progress callback mapping [0, 1] onto [lo, hi] of `progress`."""
    if progress is None:
        return None
    return lambda f: progress(lo + (hi - lo) * f)


def shown_path(path) -> str:
    """A path as a report shows it: relative to the project's folder where it is near it
    (../shared/data/imm_face_db, assets/demo/ftf), so a report does not name this machine's
    folders."""
    import os
    from pathlib import Path

    from core.paths import PROJECT_ROOT
    p = Path(path).resolve()
    try:
        rel = os.path.relpath(p, PROJECT_ROOT)
    except ValueError:
        return str(path)
    return rel if not rel.startswith("../..") else str(path)

"""Progress and cancelling for the long evaluation loops (the Orange idiom of core.render.export).

`progress(fraction, stage)` is called with a fraction in [0, 1] and a short text; `cancelled()`
returning True stops the run at the next step with `EvalCancelled`. Either may be None.
"""
from __future__ import annotations

from typing import Callable

from core.errors import ShowFaceError

Progress = Callable[[float, str], None]
Cancelled = Callable[[], bool]


class EvalCancelled(ShowFaceError):
    def __init__(self) -> None:
        super().__init__("evaluation cancelled; no report was written")


class Steps:
    """Counts the steps of one run and reports them; `part(lo, hi)` gives a sub-range for a
    nested run (e.g. `eval all` giving each of its three evaluations a third)."""

    def __init__(self, total: int, progress: Progress | None = None,
                 cancelled: Cancelled | None = None, lo: float = 0.0, hi: float = 1.0):
        self.total = max(1, int(total))
        self.done = 0
        self.progress, self.cancelled = progress, cancelled
        self.lo, self.hi = lo, hi

    def check(self) -> None:
        if self.cancelled is not None and self.cancelled():
            raise EvalCancelled()

    def step(self, stage: str = "", n: int = 1) -> None:
        """One step done (checks for a cancel first)."""
        self.check()
        self.done = min(self.total, self.done + n)
        if self.progress is not None:
            self.progress(self.lo + (self.hi - self.lo) * self.done / self.total, stage)


def scaled(progress: Progress | None, lo: float, hi: float) -> Progress | None:
    """A progress callback mapping [0, 1] onto [lo, hi] of `progress`."""
    if progress is None:
        return None
    return lambda f, stage="": progress(lo + (hi - lo) * f, stage)

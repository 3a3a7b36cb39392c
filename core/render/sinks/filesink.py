"""A file sink writes to a temporary file beside the target and renames it on close
(core.atomic), so a cancelled or failed export leaves nothing under the target name."""
from __future__ import annotations

import contextlib
from pathlib import Path

from core.atomic import atomic_path


class AtomicFileSink:
    def __init__(self, path: str | Path):
        self.path = Path(path)
        self._ctx = None
        self.tmp: Path | None = None

    def _begin(self) -> Path:
        self._ctx = atomic_path(self.path)
        self.tmp = self._ctx.__enter__()
        return self.tmp

    def _commit(self) -> None:
        ctx, self._ctx = self._ctx, None
        if ctx is not None:
            ctx.__exit__(None, None, None)

    def abort(self) -> None:
        ctx, self._ctx = self._ctx, None
        if ctx is not None:
            with contextlib.suppress(RuntimeError):
                ctx.__exit__(RuntimeError, RuntimeError("export aborted"), None)

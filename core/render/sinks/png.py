"""PNG sequence export: frame_000000.png … in a folder, built in a temporary folder beside it
and renamed into place at the end (an old folder of the same name is replaced only then).

Only a new folder, an empty one, or an earlier PNG export (nothing but frame_*.png) is used: any
other folder is the user's and is refused, never replaced."""
from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

import cv2

from core.errors import ShowFaceError
from core.render.protocols import MixedFrame


_FRAME = re.compile(r"frame_\d{6}\.png")


def _is_ours(folder: Path) -> bool:
    return all(p.is_file() and _FRAME.fullmatch(p.name) for p in folder.iterdir())


class PngSequenceSink:
    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.tmp: Path | None = None

    def open(self, width: int, height: int, fps, sample_rate: int) -> None:
        if self.path.exists() and not self.path.is_dir():
            raise ShowFaceError("a PNG sequence goes into a folder, but this is a file", file=self.path)
        if self.path.is_dir() and not _is_ours(self.path):
            raise ShowFaceError("this folder holds other files; a PNG export would replace them",
                                file=self.path, hint="choose a new or empty folder")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.", dir=self.path.parent))
        umask = os.umask(0)   # mkdtemp makes it private (0700); an export gets the usual mode
        os.umask(umask)
        os.chmod(self.tmp, 0o777 & ~umask)

    def write(self, frame: MixedFrame) -> None:
        bgr = cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR)
        cv2.imwrite(str(self.tmp / f"frame_{frame.index:06d}.png"), bgr,
                    [cv2.IMWRITE_PNG_COMPRESSION, 1])

    def close(self) -> None:
        old = None
        if self.path.exists():
            old = self.path.with_name(f".{self.path.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(self.path, old)
        os.replace(self.tmp, self.path)
        self.tmp = None
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def abort(self) -> None:
        if self.tmp is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None

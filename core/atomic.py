"""Atomic saves: write a temporary file beside the target, then rename over it.

A crash or a cancelled export never leaves a half-written file under the target name. A target
that is a stream rather than a file (/dev/stdout, a FIFO) is written into once the temporary
file is complete, never renamed over (as root a rename would replace /dev/stdout itself); a
target that is a folder is refused.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator

from core.errors import ShowFaceError


def _is_stream(target: Path) -> bool:
    return target.exists() and not target.is_file() and not target.is_dir()


@contextlib.contextmanager
def atomic_path(target: str | Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces `target`, on error it is removed."""
    target = Path(target)
    if target.is_dir():
        raise ShowFaceError("is a folder, not a file name", file=target,
                            hint="give a file name inside it")
    stream = _is_stream(target)
    try:
        if not stream:
            target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.",
                                   suffix=suffix or target.suffix or ".tmp",
                                   dir=None if stream else target.parent)
    except OSError as exc:  # name the file the user asked for, not our temporary one
        raise ShowFaceError(f"cannot write here: {exc.strerror or exc}", file=target,
                            hint="choose a folder you can write to") from None
    os.close(fd)
    tmp_path = Path(tmp)
    # mkstemp makes the file private (0600); a saved file gets the usual mode for new files.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)
    try:
        yield tmp_path
        if stream:
            with open(tmp_path, "rb") as src, open(target, "wb") as out:
                shutil.copyfileobj(src, out)
            tmp_path.unlink()
        else:
            os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def write_text_atomic(target: str | Path, text: str, encoding: str = "utf-8") -> None:
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding=encoding)


def write_bytes_atomic(target: str | Path, data: bytes) -> None:
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)

"""The GRID corpus layout: `video/ID.mpg` (sound track at 44.1 kHz) with `align/ID.align`
word alignments (`start end word` per line, in 1/25000 s; `sil` and `sp` are silences)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.speech.audio_io import read_video_audio
from core.speech.types import Word

ALIGN_UNITS_PER_S = 25000.0
SILENCE_WORDS = {"sil", "sp"}


@dataclass
class Recording:
    """One recording with its transcript; `words` (times in ms, silences left out) when known."""

    name: str
    audio: np.ndarray
    sample_rate: int
    transcript: str
    words: list[Word] | None = None


def read_align(path: str | Path) -> list[Word]:
    """Every line of a GRID .align file as a Word in ms, silences included (text "sil"/"sp")."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise ShowFaceError(f"cannot read the alignment: {exc.strerror}", file=path) from None
    words = []
    for number, line in enumerate(lines, 1):
        parts = line.split()
        if not parts:
            continue
        try:
            start, end, text = float(parts[0]), float(parts[1]), parts[2]
        except (ValueError, IndexError):
            raise ShowFaceError("expected `start end word`", file=path, line=number,
                                hint="GRID .align lines hold two times in 1/25000 s and a word") from None
        if end < start:
            raise ShowFaceError("the word ends before it starts", file=path, line=number)
        words.append(Word(text, 1000.0 * start / ALIGN_UNITS_PER_S, 1000.0 * end / ALIGN_UNITS_PER_S))
    if not any(w.text not in SILENCE_WORDS for w in words):
        raise ShowFaceError("the alignment has no words", file=path)
    return words


def spoken_words(words: list[Word]) -> list[Word]:
    return [w for w in words if w.text.lower() not in SILENCE_WORDS]


def grid_ids(grid_dir: str | Path) -> list[str]:
    """Clip ids that have both a video and an alignment, sorted."""
    grid_dir = Path(grid_dir)
    videos = {p.stem for p in (grid_dir / "video").glob("*.mpg")}
    aligns = {p.stem for p in (grid_dir / "align").glob("*.align")}
    ids = sorted(videos & aligns)
    if not ids:
        raise ShowFaceError("no GRID clips here (expected video/ID.mpg with align/ID.align)",
                            file=grid_dir)
    return ids


def load_grid_clip(grid_dir: str | Path, clip_id: str) -> Recording:
    """One clip: its sound track, the transcript spelled by its words, and the word times."""
    grid_dir = Path(grid_dir)
    words = spoken_words(read_align(grid_dir / "align" / f"{clip_id}.align"))
    audio, sr = read_video_audio(grid_dir / "video" / f"{clip_id}.mpg")
    return Recording(clip_id, audio, sr, " ".join(w.text for w in words), words)

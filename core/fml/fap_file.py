"""MPEG-4 `.fap` text files (../shared/MPEG4.md): read and write.

    # comments
    2.1 <name> <fps> <number-of-frames>
    <68 mask values 0/1>
    <frame-number> <values of the masked FAPs in FAP order>
    ... a mask line and a value line per frame

FAP 1 (viseme) takes four integers, FAP 2 (expression) six, every other FAP one.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from core.atomic import write_text_atomic
from core.errors import ShowFaceError

FAP_COUNT = 68
WIDTH = {1: 4, 2: 6}          # integers per FAP; 1 for the others

FapValue = int | tuple[int, ...]


@dataclass
class FapFrame:
    frame: int
    values: dict[int, FapValue] = field(default_factory=dict)   # FAP number -> value(s)


@dataclass
class FapSequence:
    name: str
    fps: float
    frames: list[FapFrame] = field(default_factory=list)


def _fps_text(fps: float) -> str:
    return str(int(fps)) if float(fps).is_integer() else f"{fps:.6g}"


def dumps(seq: FapSequence) -> str:
    name = re.sub(r"\s+", "_", seq.name) or "showface"
    lines = ["# MPEG-4 face animation parameters written by ShowFace",
             f"2.1 {name} {_fps_text(seq.fps)} {len(seq.frames)}"]
    for frame in seq.frames:
        mask = ["0"] * FAP_COUNT
        values: list[str] = []
        for number in sorted(frame.values):
            if not 1 <= number <= FAP_COUNT:
                raise ShowFaceError(f"FAP {number} does not exist (FAPs are 1..68)")
            mask[number - 1] = "1"
            value = frame.values[number]
            items = value if isinstance(value, tuple) else (value,)
            if len(items) != WIDTH.get(number, 1):
                raise ShowFaceError(f"FAP {number} takes {WIDTH.get(number, 1)} integers, not {len(items)}")
            values.extend(str(int(x)) for x in items)
        lines.append(" ".join(mask))
        lines.append(" ".join([str(frame.frame)] + values))
    return "\n".join(lines) + "\n"


def write(seq: FapSequence, path: str | Path) -> None:
    path = Path(path)
    text = dumps(seq)
    try:
        write_text_atomic(path, text)   # also writes into /dev/stdout or a pipe; refuses folders
    except OSError as exc:
        raise ShowFaceError(f"cannot write the file: {exc.strerror or exc}", file=str(path),
                            hint="choose a folder you can write to") from None


def loads(text: str, source: str | Path | None = None) -> FapSequence:
    file = str(source) if source is not None else "<string>"
    rows = [(i + 1, line.split()) for i, line in enumerate(text.splitlines())]
    rows = [(n, parts) for n, parts in rows if parts and not parts[0].startswith("#")]

    def fail(line: int, message: str) -> ShowFaceError:
        return ShowFaceError(message, file=file, line=line, hint="see MPEG-4 .fap format")

    if not rows:
        raise ShowFaceError("empty .fap file: expected a '2.1 NAME FPS FRAMES' header", file=file)
    line, header = rows[0]
    if len(header) != 4 or header[0] != "2.1":
        raise fail(line, "the header is not '2.1 NAME FPS FRAMES'")
    try:
        fps, count = float(header[2]), int(header[3])
    except ValueError:
        raise fail(line, f"bad frame rate {header[2]!r} or frame count {header[3]!r}") from None
    if fps <= 0 or count < 0:
        raise fail(line, "the frame rate must be positive and the frame count >= 0")
    body = rows[1:]
    if len(body) != 2 * count:
        raise fail(line, f"the header says {count} frames but the file has {len(body) / 2:g} "
                         "(a mask line and a value line each)")
    seq = FapSequence(header[1], fps)
    for k in range(count):
        (mask_line, mask), (value_line, values) = body[2 * k], body[2 * k + 1]
        if len(mask) != FAP_COUNT or any(x not in ("0", "1") for x in mask):
            raise fail(mask_line, f"a mask line has {FAP_COUNT} values, each 0 or 1")
        try:
            numbers = [int(x) for x in values]
        except ValueError:
            raise fail(value_line, "a value line holds integers only") from None
        masked = [i + 1 for i, bit in enumerate(mask) if bit == "1"]
        need = 1 + sum(WIDTH.get(n, 1) for n in masked)
        if len(numbers) != need:
            raise fail(value_line, f"the mask selects {len(masked)} FAPs needing {need - 1} values, "
                                   f"the line has {len(numbers) - 1}")
        frame = FapFrame(numbers[0])
        pos = 1
        for n in masked:
            width = WIDTH.get(n, 1)
            chunk = numbers[pos:pos + width]
            frame.values[n] = tuple(chunk) if width > 1 else chunk[0]
            pos += width
        seq.frames.append(frame)
    return seq


def read(path: str | Path) -> FapSequence:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ShowFaceError(f"cannot read .fap file: {exc.strerror}", file=path) from None
    return loads(text, source=path)

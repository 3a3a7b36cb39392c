"""`showface render story.fml -c CHARACTER -o out.mp4 [--fps 25] [--size 512] [--generator fix]
[--features-out frames.jsonl] [--event n=v]`: the whole animation with sound.

The output format comes from the suffix: .mp4 (H.264 + AAC), .wav, .fap, or a folder (no
suffix) for a PNG sequence. A progress bar goes to stderr when it is a terminal.
"""
from __future__ import annotations

import sys
import time

from core.cli.args import parse_events
from core.errors import ShowFaceError


def parse_fps(text: str):
    """--fps as an exact Fraction (core.speech.blocks.frame_rate: 29.97 -> 30000/1001)."""
    from fractions import Fraction

    from core.speech.blocks import frame_rate
    try:
        value = Fraction(text.strip())
    except (ValueError, ZeroDivisionError):
        raise ShowFaceError(f"--fps {text!r}: not a frame rate",
                            hint="e.g. --fps 25, --fps 29.97 or --fps 30000/1001") from None
    if not 1 <= value <= 120:
        raise ShowFaceError(f"--fps {text}: must be between 1 and 120")
    return frame_rate(value)


class ProgressBar:
    """A one-line bar on stderr, only when stderr is a terminal."""

    def __init__(self, label: str, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.label, self.t0, self._last = label, time.monotonic(), -1

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        pct = int(100 * fraction)
        if pct == self._last:
            return
        self._last = pct
        filled = int(30 * fraction)
        elapsed = time.monotonic() - self.t0
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {pct:3d}% "
                          f"{elapsed:5.1f}s")
        self.stream.flush()

    def done(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


def _render(args) -> int:
    from core.character import load_character
    from core.render.export import render_to_file

    fps = parse_fps(args.fps) if args.fps is not None else None
    if not 16 <= args.size <= 4096:
        raise ShowFaceError(f"--size {args.size}: must be between 16 and 4096 pixels")
    events = parse_events(args.event)
    character = load_character(args.character)
    bar = ProgressBar(f"render {args.output}")
    try:
        result = render_to_file(args.story, character, args.output, fps=fps, size=args.size,
                                generator=args.generator, events=events,
                                features_out=args.features_out, progress=bar)
    finally:
        bar.done()
    note = ""
    if result.pending:
        note = (f"; the story waits for event {result.pending['event']!r} at "
                f"{result.pending['at_ms'] / 1000:.2f}s (set it with --event)")
    print(f"{result.path}: {result.frames} frames, {result.width}x{result.height}, "
          f"{float(result.rate):.6g} fps, {float(result.frames / result.rate):.2f}s{note}",
          file=sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser("render", help="render a story with a character to MP4, WAV, .fap or PNGs")
    p.add_argument("story", help="the FML story (a file, or - for stdin)")
    p.add_argument("-c", "--character", required=True,
                   help="a character folder or the name of a bundled one (demo)")
    p.add_argument("-o", "--output", required=True,
                   help="out.mp4, out.wav, out.fap, or a folder for a PNG sequence")
    p.add_argument("--fps", default=None,
                   help="frame rate, 1 to 120: 25, 30, or NTSC's 23.976, 29.97, 59.94 (exactly "
                        "24000/1001 …; also given as 30000/1001); default the story's, else 25")
    p.add_argument("--size", type=int, default=512, help="the longer side of the frames in pixels")
    from core.render.generators import available
    p.add_argument("--generator", default="fix",
                   help="video kernel: " + ", ".join(sorted(available())) + " (default fix)")
    p.add_argument("--features-out", default=None,
                   help="write each frame's features as JSON lines to this file")
    p.add_argument("--event", action="append", metavar="NAME=VALUE",
                   help="set an FML event: name=value (at 0) or name=value@ms; repeatable")
    p.set_defaults(func=_render)

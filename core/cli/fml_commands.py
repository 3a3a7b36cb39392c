"""`showface check`, `showface timeline` and `showface fap`: FML from the command line.

Talk durations and visemes come from the speech area's providers when core.speech.provider is
installed (eSpeak NG), otherwise from the text estimate of core.fml.talk_timing.
"""
from __future__ import annotations

import sys

import core.fml as fml
from core.cli.args import parse_events
from core.errors import ShowFaceError, ValidationError


def _resolve(args) -> "fml.timeline.Timeline":
    from core.fml.talk_timing import speech_providers
    doc = fml.load(args.story)
    timing, _ = speech_providers()
    try:
        return fml.resolve(doc, events=parse_events(args.event), timing=timing)
    except ShowFaceError as exc:
        if exc.file is None:
            exc = ShowFaceError(exc.message, file=args.story, line=exc.line, col=exc.col, hint=exc.hint)
        raise exc from None


def _check(args) -> int:
    try:
        doc = fml.load(args.story)
        fml.resolve(doc)
    except ValidationError as exc:
        for problem in exc.problems:
            print(problem.format(), file=sys.stderr)
        return 2
    acts = len(doc.story.children)
    print(f"{args.story}: valid FML ({acts} act{'s' if acts != 1 else ''})")
    return 0


def _timeline(args) -> int:
    timeline = _resolve(args)
    if args.json:
        print(timeline.dumps())
        return 0
    print(f"{args.story}: {timeline.duration_ms / 1000:.3f} s at {timeline.fps:g} fps, "
          f"{len(timeline.moves)} moves")
    for mv in timeline.moves:
        what = repr(mv.text) if mv.kind == "talk" else f"{mv.type or ''} {'' if mv.val is None else f'{mv.val:g}'}"
        print(f"  {mv.start_ms:9.0f} {mv.end_ms:9.0f}  act {mv.act + 1}  {mv.kind:<5} {what.strip()}")
    if timeline.pending:
        print(f"  waits at {timeline.pending['at_ms']:.0f} ms for event {timeline.pending['event']!r}")
    return 0


def _fap(args) -> int:
    from pathlib import Path

    from core.fml import fap_file
    from core.fml.mpeg4 import timeline_to_faps
    from core.fml.talk_timing import speech_providers
    if args.fps is not None and not 0 < args.fps <= 240:
        raise ShowFaceError(f"--fps {args.fps:g} is outside 0..240")
    timeline = _resolve(args)
    _, visemes = speech_providers()
    seq = timeline_to_faps(timeline, fps=args.fps, visemes=visemes, name=Path(args.story).stem)
    fap_file.write(seq, args.output)
    note = f" (stops where it waits for event {timeline.pending['event']!r})" if timeline.pending else ""
    # into /dev/stdout or a pipe, the summary must not mix with the data
    print(f"{args.output}: {len(seq.frames)} frames at {seq.fps:g} fps{note}",
          file=sys.stdout if Path(args.output).is_file() else sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser("check", help="validate an FML story (errors as FILE:LINE:COL: message)")
    p.add_argument("story")
    p.set_defaults(func=_check)

    event_help = "set an event before resolving: name=value (at 0) or name=value@ms; repeatable"
    p = sub.add_parser("timeline", help="the resolved timeline of an FML story")
    p.add_argument("story")
    p.add_argument("--json", action="store_true", help="print it as JSON (DESIGN.md format)")
    p.add_argument("--event", action="append", default=[], metavar="NAME=VALUE", help=event_help)
    p.set_defaults(func=_timeline)

    p = sub.add_parser("fap", help="translate an FML story to an MPEG-4 .fap file")
    p.add_argument("story")
    p.add_argument("-o", "--output", required=True, help="the .fap file to write")
    p.add_argument("--fps", type=float, default=None, help="frame rate (default: the story's, or 25)")
    p.add_argument("--event", action="append", default=[], metavar="NAME=VALUE", help=event_help)
    p.set_defaults(func=_fap)


"""`showface voice build`: a personalized diphone voice from recordings of one person.

    showface voice build DIR -o VOICE          DIR/*.wav, each with DIR/NAME.txt (its transcript)
    showface voice build DIR --grid -o VOICE   a GRID-layout folder: video/*.mpg + align/*.align
"""
from __future__ import annotations

import sys
from pathlib import Path

from core.errors import ShowFaceError


def _wav_recordings(folder: Path):
    from core.speech.diphone.recordings import wav_recordings  # noqa: PLC0415 - shared with the studio
    return wav_recordings(folder)


def _grid_recordings(folder: Path, limit: int | None):
    from core.speech.diphone.grid import grid_ids, load_grid_clip  # noqa: PLC0415

    ids = grid_ids(folder)
    return [load_grid_clip(folder, i) for i in (ids[:limit] if limit else ids)]


def _check_output(out: Path) -> None:
    """Refuse an output that cannot become a voice folder before the (long) build, not after."""
    if out.exists() and not out.is_dir():
        raise ShowFaceError("is a file, not a voice folder", file=out,
                            hint="give the name of a folder to write the voice to")
    existing = out
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ShowFaceError(f"cannot make the voice folder here: {existing} is a file", file=out,
                            hint="choose a folder you can write to")


def _build(args) -> int:
    from core.speech.diphone.bank import build_bank  # noqa: PLC0415

    folder = Path(args.dir)
    if args.limit is not None and args.limit < 1:
        raise ShowFaceError(f"--limit {args.limit}: give the number of recordings to use (1 or more)")
    _check_output(Path(args.output))
    if not folder.is_dir():
        raise ShowFaceError("no such folder", file=folder)
    recs = _grid_recordings(folder, args.limit) if args.grid else _wav_recordings(folder)
    if args.limit and not args.grid:
        recs = recs[:args.limit]
    name = args.name or Path(args.output).name
    progress = None
    if not args.quiet:
        def progress(f):
            print(f"\rbuilding: {100 * f:3.0f}%", end="", file=sys.stderr, flush=True)
    bank = build_bank(recs, progress, name=name)
    if progress:
        print(file=sys.stderr)
    try:
        bank.save(args.output)
    except OSError as exc:
        raise ShowFaceError(f"cannot write the voice: {exc.strerror or exc}", file=args.output,
                            hint="choose a folder you can write to") from None
    report = bank.report
    print(f"voice {name!r} -> {args.output}")
    print(report.summary())
    print("found:   " + " ".join(f"{k}({n})" for k, n in report.found.items()))
    shown = report.missing[:40]
    print(f"missing: {' '.join(shown)}" + (f" … and {len(report.missing) - len(shown)} more"
                                             if len(report.missing) > len(shown) else ""))
    for failed in report.failed:
        print(f"failed:  {failed}")
    print("missing diphones fall back to the nearest phoneme class (core.speech.diphone.classes)")
    return 0


def register(sub) -> None:
    p = sub.add_parser("voice", help="personalized diphone voices")
    vsub = p.add_subparsers(dest="voice_command", metavar="ACTION")
    b = vsub.add_parser("build", help="build a diphone voice from recordings and transcripts")
    b.add_argument("dir", help="folder of NAME.wav + NAME.txt (or a GRID folder with --grid)")
    b.add_argument("-o", "--output", required=True, help="voice folder to write")
    b.add_argument("--grid", action="store_true",
                   help="DIR is GRID-layout: video/*.mpg with align/*.align word alignments")
    b.add_argument("--limit", type=int, default=None, help="use only the first N recordings")
    b.add_argument("--name", default=None, help="the voice's name (default: the output folder's)")
    b.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    b.set_defaults(func=_build)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])

"""`showface eval realism|lipsync|timeliness|transfer|all`: thesis chapter 6 as measurements ShowFace runs
on itself. Each writes a report folder (report.md, report.json, PNG plots); progress goes to
stderr when it is a terminal; a bad data folder is exit 2 with a message.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from core.errors import ShowFaceError


class _Progress:
    """progress(fraction) and note(stage) as one line on stderr, only on a terminal."""

    def __init__(self, label: str, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.label, self.t0, self._last = label, time.monotonic(), None
        self.fraction, self.stage = 0.0, ""

    def note(self, stage: str) -> None:
        self.stage = stage

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        stage = self.stage
        key = (int(100 * fraction), stage)
        if key == self._last:
            return
        self._last = key
        self.stream.write(f"\r{self.label} {key[0]:3d}% {time.monotonic() - self.t0:6.1f}s "
                          f"{stage[:50]:<50}")
        self.stream.flush()

    def done(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


def _folder(path: str, what: str, hint: str) -> Path:
    p = Path(path)
    if not p.is_dir():
        raise ShowFaceError(f"{what} not found (not a folder)", file=p, hint=hint)
    return p


def _csv(text: str | None) -> list[str] | None:
    return [t.strip() for t in text.split(",") if t.strip()] if text else None


def _command() -> str:
    """The command line as typed (for the report), with the program's own name."""
    return " ".join(["showface", *sys.argv[1:]]) if sys.argv and sys.argv[1:2] == ["eval"] \
        else "showface eval"


def _run(label, fn):
    bar = _Progress(label)
    try:
        return fn(bar)
    finally:
        bar.done()


def _realism_kwargs(args) -> dict:
    kw = {}
    if args.subjects is not None:
        if args.subjects < 2:
            raise ShowFaceError(f"--subjects {args.subjects}: need at least 2 people")
        kw["subjects"] = args.subjects
    if args.generators:
        kw["generators"] = _csv(args.generators)
    if args.states:
        kw["states"] = _csv(args.states)
    return kw


def _lipsync_kwargs(args) -> dict:
    kw = {}
    if args.clips is not None:
        if args.clips < 1:
            raise ShowFaceError(f"--clips {args.clips}: need at least one test clip")
        kw["n_test"] = args.clips
    if args.train is not None:
        if args.train < 1:
            raise ShowFaceError(f"--train {args.train}: need at least one training clip")
        kw["n_train"] = args.train
    if args.ftf:
        kw["ftf_dir"] = _folder(args.ftf, "FTF library folder", "a folder of FTF .json files")
    return kw


def _realism(args) -> int:
    from core.eval.realism import run_realism
    from core.eval.report import write_realism
    data = _folder(args.data, "IMM data folder", "give the folder with NN-Kg.jpg and NN-Kg.asf")
    kw = _realism_kwargs(args)
    run = _run("eval realism", lambda p: run_realism(data, progress=p, note=p.note, **kw))
    print(write_realism(args.output, run, _command()) / "report.md", file=sys.stderr)
    return 0


def _lipsync(args) -> int:
    from core.eval.lipsync import run_lipsync
    from core.eval.report import write_lipsync
    data = _folder(args.video_dir, "GRID folder",
                   "give the folder with video/ID.mpg and align/ID.align")
    kw = _lipsync_kwargs(args)
    run = _run("eval lipsync", lambda p: run_lipsync(data, progress=p, note=p.note, **kw))
    print(write_lipsync(args.output, run, _command()) / "report.md", file=sys.stderr)
    return 0


def _timeliness(args) -> int:
    from core.eval.report import write_timeliness
    from core.eval.timeliness import run_timeliness
    sizes = [int(s) for s in _csv(args.sizes)] if args.sizes else None
    if sizes and any(not 16 <= s <= 4096 for s in sizes):
        raise ShowFaceError(f"--sizes {args.sizes}: each must be between 16 and 4096 pixels")
    run = _run("eval timeliness", lambda p: run_timeliness(sizes=sizes, quick=args.quick,
                                                           progress=p, note=p.note))
    print(write_timeliness(args.output, run, _command()) / "report.md", file=sys.stderr)
    return 0


def _transfer(args) -> int:
    import json
    from core.eval.transfer import format_table, transfer_table
    data = _folder(args.data, "IMM data folder", "give the folder with NN-Kg.jpg and NN-Kg.asf")
    if args.subjects is not None and args.subjects < 3:
        raise ShowFaceError(f"--subjects {args.subjects}: need at least 3 people")
    people = list(range(1, args.subjects + 1)) if args.subjects else None
    rows = transfer_table(data, people)
    print(json.dumps(rows, indent=1) if args.json else format_table(rows))
    return 0


def _all(args) -> int:
    from core.eval.lipsync import run_lipsync
    from core.eval.progress import scaled
    from core.eval.realism import run_realism
    from core.eval.report import write_all
    from core.eval.timeliness import run_timeliness
    from core.paths import shared_data
    imm = _folder(args.imm or str(shared_data() / "imm_face_db"), "IMM data folder",
                  "give --imm DIR")
    grid = _folder(args.grid or str(shared_data() / "grid_s1"), "GRID folder", "give --grid DIR")
    rk, lk = _realism_kwargs(args), _lipsync_kwargs(args)

    def work(p):
        r = run_realism(imm, progress=scaled(p, 0.0, 0.5), note=p.note, **rk)
        ls = run_lipsync(grid, progress=scaled(p, 0.5, 0.9), note=p.note, **lk)
        t = run_timeliness(quick=args.quick, progress=scaled(p, 0.9, 1.0), note=p.note)
        return r, ls, t
    r, ls, t = _run("eval all", work)
    print(write_all(args.output, r, ls, t, _command()) / "report.md", file=sys.stderr)
    return 0


def _add_realism_options(p) -> None:
    p.add_argument("--subjects", type=int, help="use the first N people (default: all)")
    p.add_argument("--generators", help="comma-separated: fix,morph (default both)")
    p.add_argument("--states", help="comma-separated: smile,turn_right,turn_left,expression "
                                    "(default: smile,turn_right,turn_left)")


def _add_lipsync_options(p) -> None:
    p.add_argument("--clips", type=int, help="number of held-out test clips (default 3)")
    p.add_argument("--train", type=int, help="number of clips the voice is built from "
                                             "(default: all others)")
    p.add_argument("--ftf", help="FTF library folder for the speaker's character "
                                 "(default: the demo character's, assets/demo/ftf)")


def register(sub) -> None:
    p = sub.add_parser("eval", help="measure ShowFace against real data (thesis ch. 6)")
    esub = p.add_subparsers(dest="eval_command", metavar="EVALUATION")
    r = esub.add_parser("realism", help="generated faces vs real photos (eq. 6.1, 6.2, validity)")
    r.add_argument("data", help="IMM face database folder (NN-Kg.jpg + NN-Kg.asf)")
    r.add_argument("-o", "--output", required=True, help="report folder")
    _add_realism_options(r)
    r.set_defaults(func=_realism)
    ls = esub.add_parser("lipsync", help="animated mouth vs the real video's, speech distance")
    ls.add_argument("video_dir", help="GRID speaker folder (video/ID.mpg + align/ID.align)")
    ls.add_argument("-o", "--output", required=True, help="report folder")
    _add_lipsync_options(ls)
    ls.set_defaults(func=_lipsync)
    t = esub.add_parser("timeliness", help="frames per second and real-time factor here")
    t.add_argument("-o", "--output", required=True, help="report folder")
    t.add_argument("--sizes", help="comma-separated output sizes (default 256,512,1024)")
    t.add_argument("--quick", action="store_true", help="fewer frames, a shorter render")
    t.set_defaults(func=_timeliness)
    tr = esub.add_parser("transfer", help="FTFs learned on some IMM people applied to others: "
                         "feature error vs untransformed (issue 3's table)")
    tr.add_argument("data", help="IMM face database folder (NN-Kg.jpg + NN-Kg.asf)")
    tr.add_argument("--subjects", type=int, help="use the first N people (default: all)")
    tr.add_argument("--json", action="store_true", help="print the rows as JSON")
    tr.set_defaults(func=_transfer)
    a = esub.add_parser("all", help="all three, with the combined criteria table")
    a.add_argument("-o", "--output", required=True, help="report folder")
    a.add_argument("--imm", help="IMM folder (default ../shared/data/imm_face_db)")
    a.add_argument("--grid", help="GRID folder (default ../shared/data/grid_s1)")
    a.add_argument("--quick", action="store_true", help="quick timeliness measurement")
    _add_realism_options(a)
    _add_lipsync_options(a)
    a.set_defaults(func=_all)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])

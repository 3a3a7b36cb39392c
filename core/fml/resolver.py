"""Timeline resolution (thesis §3.4–3.5, DESIGN.md): from a Document and an event log to the
timed moves of a Timeline.

Rules: acts play one after another and each plays its children like a `seq`; `seq` children
follow each other, `par` children start together; `begin` is an offset from the previous
sibling's end (seq) or the container's start (par); `end` counts from the same origin as
`begin`, `duration` from the element's own start (an excl's: when its choice starts, after the
wait), and `end` wins. A container's `duration` is
the length of one iteration; its `end` bounds the whole (no iteration starts after it). A
move's own timing wins over its container's: moves are never cut. Moves without timing last
DEFAULT_MOVE_MS (talk: as long as the voice; nop: 0); an `expr` without `val` is at 100 %.

`repeat="N"` plays N times; `repeat="event"` reads the event at the start of each iteration:
negative keeps looping, then a value N >= 0 counts down like a number (0 stops). An indefinite
loop whose event is never set again is unrolled for LOOP_HORIZON_MS after the last setting and
then reported as pending on that event.

`excl ev_name="e"` waiting from W takes the value of e current at W, else the first later
setting, that matches a child's `ev_val`; that child starts at max(W, the setting's time). With
none, the timeline stops there: `pending = {"event": e, "at_ms": W}` and only moves starting
before W are kept (they are the same whatever is set later, so frames stay a function of time).
"""
from __future__ import annotations

import math

from core.errors import ShowFaceError
from core.fml import model as m
from core.fml import values as v
from core.fml.events import EventLog
from core.fml.talk_timing import EstimatedTalkTiming, TalkTiming
from core.fml.templates import expand
from core.fml.timeline import ResolvedMove, Timeline

DEFAULT_MOVE_MS = 1000.0
DEFAULT_FPS = 25.0
LOOP_HORIZON_MS = 60_000.0
MAX_ITERATIONS = 100_000
INF = math.inf


def child_paths(children: list[m.Node], parent: str) -> list[tuple[m.Node, str]]:
    """XPath-like paths; an index only where siblings share a tag (as lxml's getpath)."""
    counts: dict[str, int] = {}
    for c in children:
        counts[c.TAG] = counts.get(c.TAG, 0) + 1
    seen: dict[str, int] = {}
    out = []
    for c in children:
        seen[c.TAG] = seen.get(c.TAG, 0) + 1
        suffix = f"[{seen[c.TAG]}]" if counts[c.TAG] > 1 else ""
        out.append((c, f"{parent}/{c.TAG}{suffix}"))
    return out


class _Resolver:
    def __init__(self, doc: m.Document, log: EventLog, timing: TalkTiming):
        self.doc = doc
        self.log = log
        self.timing = timing
        self.templates = doc.model.templates
        self.moves: list[ResolvedMove] = []
        self.pending: list[tuple[float, str]] = []
        self.act = 0
        self.iterations = 0

    def fail(self, node: m.Node, message: str) -> ShowFaceError:
        return ShowFaceError(message, file=self.doc.source, line=node.line, col=node.col)

    def clock(self, node: m.Node, attr: str) -> float | None:
        text = getattr(node, attr, None)
        if text is None:
            return None
        try:
            return v.clock_ms(text)
        except ValueError as exc:
            raise self.fail(node, f"<{node.TAG} {attr}>: {exc}") from None

    def story(self) -> float:
        t = 0.0
        for self.act, (act, path) in enumerate(child_paths(self.doc.story.children, "/fml/story")):
            t = self.sequence(act.children, t, path)
        return t

    def sequence(self, children: list[m.Node], start: float, parent: str) -> float:
        t = start
        for child, path in child_paths(children, parent):
            if t == INF:
                return INF
            t = self.place(child, t, path)
        return t

    def parallel(self, children: list[m.Node], start: float, parent: str) -> float:
        end = start
        for child, path in child_paths(children, parent):
            end = max(end, self.place(child, start, path))
        return end

    def place(self, node: m.Node, origin: float, path: str) -> float:
        """Emit the node's moves from `origin`; return where its next sibling's origin is."""
        if origin == INF:
            return INF
        if isinstance(node, m.Behaviour):
            try:
                seq = expand(node, self.templates)
            except ShowFaceError as exc:
                raise self.fail(node, exc.message) from None
            return self.sequence(seq.children, origin, path)
        start = origin + (self.clock(node, "begin") or 0.0)
        end_attr, dur = self.clock(node, "end"), self.clock(node, "duration")
        if isinstance(node, m.Move):
            if end_attr is not None:
                end = max(origin + end_attr, start)
            elif dur is not None:
                end = start + dur
            else:
                end = start + self.natural_ms(node)
            self.emit(node, start, end, path)
            return end
        return self.container(node, start, origin, end_attr, dur, path)

    def natural_ms(self, node: m.Move) -> float:
        if isinstance(node, m.Talk):
            return float(self.timing.duration_ms(node.text, node))
        return 0.0 if isinstance(node, m.Nop) else DEFAULT_MOVE_MS

    def emit(self, node: m.Move, start: float, end: float, path: str) -> None:
        try:
            self._emit(node, start, end, path)
        except ValueError as exc:     # a value an edit left invalid (the parser checks them)
            raise self.fail(node, f"<{node.TAG}>: {exc}") from None

    def _emit(self, node: m.Move, start: float, end: float, path: str) -> None:
        kind, typ, val, text = node.TAG, None, None, None
        if isinstance(node, m.Talk):
            text = node.text
        elif isinstance(node, m.Expr):
            typ, val = v.expr_type(node.type), v.expr_val(node.val) if node.val is not None else 100.0
        elif isinstance(node, m.Hdmv):
            typ, val = v.head_axis(node.type), v.head_val(node.val)
        elif isinstance(node, m.Fap):
            typ, val = str(v.fap_number(node.type)), v.number(node.val, "fap value")
        self.moves.append(ResolvedMove(kind, typ, val, text, start, end, self.act, path, node))

    def container(self, node: m.Container, start: float, origin: float, end_attr, dur,
                  path: str) -> float:
        limit = origin + end_attr if end_attr is not None else INF
        repeat = node.repeat.strip() if node.repeat is not None else "1"
        count = v.repeat_count(repeat)
        remaining = int(count) if count is not None else None
        t = start
        while t < limit:
            if remaining is None:            # repeat="event": read it as this iteration starts
                value = self.log.value_at(repeat, t)
                if not isinstance(value, float):
                    raise self.fail(node, f"repeat event {repeat!r} has the value {value!r} at "
                                          f"{t:.0f} ms; it must be a number")
                if value >= 0:
                    remaining = int(value)
                elif not self.log.changes_after(repeat, t) and t > self.horizon(repeat):
                    self.pending.append((t, repeat))
                    return INF
            if remaining is not None:
                if remaining <= 0:
                    break
                remaining -= 1
            self.iterations += 1
            if self.iterations > MAX_ITERATIONS:
                raise self.fail(node, f"more than {MAX_ITERATIONS} loop iterations; is a repeat "
                                      "event never set?")
            iteration_end, own_start = self.content(node, t, path)
            if dur is not None and iteration_end != INF:
                iteration_end = own_start + dur
            if iteration_end <= t and remaining is None:
                # an empty indefinite iteration: nothing happens until the event changes
                later = self.log.changes_after(repeat, t)
                iteration_end = later[0].set_at_ms if later else INF
            t = iteration_end
            if t == INF:
                return INF
        return limit if limit != INF else t

    def horizon(self, event: str) -> float:
        settings = [e.set_at_ms for e in self.log.settings(event) if e.set_at_ms != -INF]
        return max(settings, default=0.0) + LOOP_HORIZON_MS

    def content(self, node: m.Container, t: float, path: str) -> tuple[float, float]:
        """One pass: (its end, where its own time starts — an excl's after its wait)."""
        if isinstance(node, m.Seq):
            return self.sequence(node.children, t, path), t
        if isinstance(node, m.Par):
            return self.parallel(node.children, t, path), t
        return self.exclusive(node, t, path)

    def exclusive(self, node: m.Excl, wait_from: float, path: str) -> tuple[float, float]:
        choices = child_paths(node.children, path)
        current = self.log.value_at(node.ev_name, wait_from)
        candidates = [(wait_from, current)] + [(e.set_at_ms, v.event_value(e.value))
                                              for e in self.log.changes_after(node.ev_name, wait_from)]
        for at, value in candidates:
            for child, child_path in choices:
                if v.same_event_value(child.ev_val, value):
                    branch = max(wait_from, at)
                    return self.place(child, branch, child_path), branch
        self.pending.append((wait_from, node.ev_name))
        return INF, INF


def resolve(doc: m.Document, events=None, timing: TalkTiming | None = None,
            fps: float | None = None) -> Timeline:
    """Resolve `doc` with `events` (name -> value set at 0, (name, value, at_ms) entries or an
    EventLog) and a talk duration provider (default: the text estimate)."""
    declared = {e.name: e.val for e in doc.model.of(m.Event)}
    log = EventLog.build(declared, events)
    resolver = _Resolver(doc, log, timing or EstimatedTalkTiming())
    try:
        story_end = resolver.story()
    except RecursionError:
        raise ShowFaceError("the story nests too deeply to resolve (templates within templates?)",
                            file=doc.source, hint="flatten its containers or templates") from None
    moves = resolver.moves
    pending = None
    if resolver.pending:
        at, event = min(resolver.pending)
        pending = {"event": event, "at_ms": at}
        moves = [mv for mv in moves if mv.start_ms < at]
        duration = at
    else:
        duration = max([story_end] + [mv.end_ms for mv in moves])
    if fps is None:
        fps_text = doc.model.params.get("fps")
        fps = v.number(fps_text, "fps") if fps_text is not None else DEFAULT_FPS
    return Timeline(moves=moves, duration_ms=duration, pending=pending, fps=float(fps),
                    head_limits=head_limits(doc.model))


# <range type val>: how far the head may turn that way (thesis §3.3). FaceState's signs:
# yaw + = to the subject's left, pitch + = down; yaw/pitch/roll give a symmetric limit.
_RANGE_SIDE = {"left": ("yaw", 1), "right": ("yaw", -1), "down": ("pitch", 1), "up": ("pitch", -1)}


def head_limits(model: m.Model) -> dict[str, tuple[float, float]]:
    limits: dict[str, list[float]] = {}
    for r in model.of(m.Range):
        kind, amount = v.range_type(r.type), abs(v.number(r.val, "range"))
        if kind in _RANGE_SIDE:
            axis, sign = _RANGE_SIDE[kind]
            low, high = limits.setdefault(axis, [-INF, INF])
            limits[axis] = [low, amount] if sign > 0 else [-amount, high]
        else:
            limits[kind] = [-amount, amount]
    return {axis: (lo, hi) for axis, (lo, hi) in limits.items()}

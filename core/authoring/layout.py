"""Block layout of a story for the timeline editor: what to draw where, as plain data.

Rows: one track per kind of move (speech: talk and nop, expression, head, fap) on the main lane;
every `excl` branch gets a lane of its own labelled by its event value, whether it is taken or
not (a branch not taken is laid out by resolving the story as if its value were set). Acts are
sections; seq, par, excl and behaviours are groups; repeated rounds of a move are blocks with
`iteration > 0`. A move that comes from a template is shown but edited through its behaviour.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from core.authoring.spans import container_spans
from core.fml import model as m
from core.fml import resolve
from core.fml.edits import find
from core.fml.resolver import child_paths

TRACKS = ("speech", "expression", "head", "fap")
TRACK_OF = {"talk": "speech", "nop": "speech", "expr": "expression", "hdmv": "head", "fap": "fap"}
MAIN = "main"


@dataclass(frozen=True)
class Block:
    id: str                 # path#iteration: stable while the document does not change shape
    kind: str               # talk expr hdmv fap nop
    track: str
    lane: str               # MAIN or a branch lane's key
    start_ms: float
    end_ms: float
    label: str
    path: str
    node: object = field(compare=False, repr=False)      # the model node an edit changes
    iteration: int = 0
    editable: bool = True   # False inside a behaviour: edit the behaviour instead


@dataclass(frozen=True)
class Group:
    kind: str               # seq par excl behaviour
    path: str
    node: object = field(compare=False, repr=False)
    start_ms: float = 0.0
    end_ms: float = 0.0
    depth: int = 0          # containers above it in its act
    lane: str = MAIN
    label: str = ""


@dataclass(frozen=True)
class Section:
    act: int
    path: str
    node: object = field(compare=False, repr=False)
    start_ms: float = 0.0
    end_ms: float = 0.0


@dataclass(frozen=True)
class Lane:
    key: str
    label: str              # e.g. "mood = 0"
    excl_path: str
    branch_path: str
    ev_name: str
    ev_val: str
    state: str              # "taken", "waiting" (the story waits here) or "not taken"
    node: object = field(compare=False, repr=False, default=None)


@dataclass
class Layout:
    blocks: list[Block]
    groups: list[Group]
    sections: list[Section]
    lanes: list[Lane]
    duration_ms: float      # of what is drawn (a waiting story shown past its decision)
    fps: float
    pending: dict | None
    played_ms: float = 0.0  # how long it plays with the events as set

    def block(self, block_id: str) -> Block | None:
        return next((b for b in self.blocks if b.id == block_id), None)

    def lane(self, key: str) -> Lane | None:
        return next((ln for ln in self.lanes if ln.key == key), None)

    def edges(self, exclude: str | None = None) -> list[float]:
        """Block starts and ends, section bounds: what a dragged edge snaps to."""
        out = {0.0}
        for b in self.blocks:
            if b.id != exclude:
                out.update((b.start_ms, b.end_ms))
        for s in self.sections:
            out.update((s.start_ms, s.end_ms))
        return sorted(out)

    def blocks_of(self, node) -> list[Block]:
        return [b for b in self.blocks if b.node is node]


def label_of(node: m.Node) -> str:
    if isinstance(node, m.Talk):
        return node.text
    if isinstance(node, (m.Expr, m.Hdmv, m.Fap)):
        prefix = "FAP " if isinstance(node, m.Fap) else ""
        return f"{prefix}{node.type} {node.val}" if node.val is not None else f"{prefix}{node.type}"
    if isinstance(node, m.Nop):
        return "pause"
    return node.TAG


def _branches(doc: m.Document) -> list[tuple[m.Excl, str, m.Node, str]]:
    """(excl, excl path, branch node, branch path) for every excl in the story (one walk down
    with the paths: asking each excl for its parents is quadratic in a long story)."""
    out = []

    def visit(node: m.Node, path: str) -> None:
        pairs = child_paths(getattr(node, "children", None) or [], path)
        if isinstance(node, m.Excl):
            out.extend((node, path, child, cpath) for child, cpath in pairs
                       if child.ev_val is not None)
        for child, cpath in pairs:
            visit(child, cpath)

    visit(doc.story, "/fml/story")
    return out


def _nodes_by_path(doc: m.Document) -> dict[str, m.Node]:
    """Every story node by its path (one walk; find() per move is quadratic in a long story)."""
    out: dict[str, m.Node] = {}
    stack = [(doc.story, "/fml/story")]
    while stack:
        node, path = stack.pop()
        out[path] = node
        stack.extend(child_paths(getattr(node, "children", None) or [], path))
    return out


def _node_at(doc: m.Document, by_path: dict, path: str, fallback: m.Node) -> m.Node:
    """What find(doc, path) gives (a path inside a behaviour's template: the behaviour), else
    `fallback`."""
    node = by_path.get(path)
    if node is not None:
        return node
    for prefix in _prefixes(path):
        if isinstance(by_path.get(prefix), m.Behaviour):
            return by_path[prefix]
    try:
        return find(doc, path)
    except Exception:  # noqa: BLE001
        return fallback


def _under(path: str, prefix: str) -> bool:
    return path == prefix or path.startswith(prefix + "/")


def _prefixes(path: str):
    """path, then each of its ancestors' paths (longest first)."""
    yield path
    k = path.rfind("/")
    while k > 0:
        yield path[:k]
        k = path.rfind("/", 0, k)


def _innermost(path: str, branch_paths) -> str | None:
    """The deepest branch `path` is in (or is); a set of branch paths is looked up by prefix."""
    if not isinstance(branch_paths, (set, frozenset)):
        branch_paths = set(branch_paths)
    return next((p for p in _prefixes(path) if p in branch_paths), None)


@dataclass
class _Alternative:
    """The story resolved with one branch's value chosen, indexed by branch (made once for all
    the excls that this choice of events lays out)."""
    firsts: dict          # branch path -> {move path: [its moves]}, innermost branch only
    span_end: dict        # container path -> end of its first span
    spans_under: dict     # branch path -> the container spans inside it (at any depth)

    @classmethod
    def of(cls, doc, events, timing, branch_set) -> "_Alternative | None":
        try:
            other = resolve(doc, events=events, timing=timing)
            other_spans = container_spans(doc, events, timing)
        except Exception:  # noqa: BLE001 - a branch that cannot be laid out is drawn empty
            return None
        firsts: dict = {}
        for mv in other.moves:
            inner = _innermost(mv.path, branch_set)
            if inner is not None:
                firsts.setdefault(inner, {}).setdefault(mv.path, []).append(mv)
        span_end, spans_under = {}, {}
        for sp in other_spans:
            span_end.setdefault(sp.path, sp.end_ms)
            for p in _prefixes(sp.path):
                if p in branch_set:
                    spans_under.setdefault(p, []).append(sp)
        return cls(firsts, span_end, spans_under)


NO_CHOICE = "\u2205"   # an event value no branch has: the excl waits again after the shown round


def _display_events(doc, events, timing, limit: int = 8):
    """The events to lay the story out with: the user's, plus — where the story would wait at an
    excl — its first branch's value for that one decision, so what follows can be shown too."""
    events = list(events or ())
    excls = {}
    for excl, _p, child, _cp in _branches(doc):
        excls.setdefault(excl.ev_name, child.ev_val)
    timeline = resolve(doc, events=events, timing=timing)
    waiting = timeline.pending
    assumed: set[str] = set()
    for _ in range(limit):
        pend = timeline.pending
        if not pend or pend["event"] not in excls or pend["event"] in assumed:
            break
        assumed.add(pend["event"])
        at = float(pend["at_ms"])
        events += [(pend["event"], excls[pend["event"]], at), (pend["event"], NO_CHOICE, at + 1e-3)]
        timeline = resolve(doc, events=events, timing=timing)
    return events, timeline, waiting


def layout(doc: m.Document, events=None, timing=None) -> Layout:
    """The layout of `doc` with `events` ((name, value, at_ms) entries or name -> value)."""
    if isinstance(events, dict):
        events = [(str(k), str(v), 0.0) for k, v in events.items()]
    real = resolve(doc, events=events, timing=timing)
    shown_events, timeline, waiting = _display_events(doc, events, timing)
    branches = _branches(doc)
    branch_paths = [bp for _e, _ep, _c, bp in branches]
    real_paths = {mv.path for mv in real.moves}
    branch_set = set(branch_paths)
    moves = [(mv, _innermost(mv.path, branch_set) or MAIN) for mv in timeline.moves]
    spans = container_spans(doc, shown_events, timing)
    shown_lanes = {lane for _mv, lane in moves}
    taken_under = {p for mv in real.moves for p in _prefixes(mv.path)}
    alternatives: dict[tuple, _Alternative | None] = {}
    lanes: list[Lane] = []
    for excl, epath, child, bpath in branches:
        if _under(bpath, "/fml/story") and bpath not in shown_lanes:   # a branch not taken
            alt = [e for e in shown_events if e[0] != excl.ev_name] + [(excl.ev_name, child.ev_val, 0.0)]
            key = tuple(alt)
            if key not in alternatives:   # excls on the same event share one resolution
                alternatives[key] = _Alternative.of(doc, alt, timing, branch_set)
            other = alternatives[key]
            if other is not None:
                firsts = other.firsts.get(bpath, {})
                first_round = min((ms[0].start_ms for ms in firsts.values()), default=0.0)
                end_round = other.span_end.get(bpath, min((ms[0].end_ms for ms in firsts.values()),
                                                          default=0.0))
                moves += [(mv, bpath) for ms in firsts.values() for mv in ms
                          if mv.start_ms < end_round or mv is ms[0]]
                spans += [sp for sp in other.spans_under.get(bpath, ())
                          if sp.start_ms >= first_round and sp.start_ms < end_round]
        taken = bpath in taken_under
        state = "taken" if taken else "not taken"
        if waiting and not taken and waiting["event"] == excl.ev_name:
            state = "waiting"
        lanes.append(Lane(bpath, f"{excl.ev_name} = {child.ev_val}", epath, bpath, excl.ev_name,
                          child.ev_val, state, child))

    blocks, seen = [], {}
    by_path = _nodes_by_path(doc)
    for mv, lane in sorted(moves, key=lambda x: x[0].start_ms):
        it = seen.get((mv.path, lane), 0)
        seen[(mv.path, lane)] = it + 1
        node = _node_at(doc, by_path, mv.path, mv.node)
        own = isinstance(node, m.Move) and node.TAG == mv.kind
        label = label_of(mv.node if mv.node is not None and not own else node)
        blocks.append(Block(f"{mv.path}#{it}", mv.kind, TRACK_OF[mv.kind], lane, mv.start_ms,
                            mv.end_ms, label, mv.path, node, it, own))

    duration = timeline.duration_ms
    groups, sections = _groups(spans, branch_set, duration)
    return Layout(blocks, groups, sections, lanes, duration, real.fps, real.pending, real.duration_ms)


def _groups(spans, branch_set, duration):
    groups, sections, seen = [], [], set()
    for span in spans:
        # what comes after a decision still waiting starts (and ends) where the story waits
        start = min(span.start_ms, duration)
        end = duration if span.end_ms == math.inf else span.end_ms
        if isinstance(span.node, m.Act):
            sections.append(Section(span.act, span.path, span.node, start, max(start, end)))
            continue
        if start == math.inf:
            continue
        if _inside_behaviour(span.path) or (span.path, span.start_ms) in seen:
            continue
        seen.add((span.path, span.start_ms))
        lane = _innermost(span.path, branch_set) or MAIN
        depth = span.path.count("/") - 4
        node = span.node
        label = node.TAG
        if isinstance(node, m.Behaviour):
            params = ", ".join(f"{k}={v}" for k, v in node.params.items())
            label = f"{node.name}({params})"
        elif isinstance(node, m.Excl):
            label = f"excl on {node.ev_name}"
        if getattr(node, "repeat", None) not in (None, "1"):
            label += f" ×{node.repeat}"
        groups.append(Group(node.TAG, span.path, node, start, max(start, end), depth, lane, label))
    sections.sort(key=lambda s: s.act)
    return groups, sections


def _inside_behaviour(path: str) -> bool:
    steps = path.split("/")
    return any(s.startswith("behaviour") for s in steps[:-1])

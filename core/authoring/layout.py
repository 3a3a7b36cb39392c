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
from core.fml.edits import find, path_of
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
    """(excl, excl path, branch node, branch path) for every excl in the story."""
    out = []
    for node in doc.walk():
        if isinstance(node, m.Excl) and _in_story(doc, node):
            path = path_of(doc, node)
            for child, cpath in child_paths(node.children, path):
                if child.ev_val is not None:
                    out.append((node, path, child, cpath))
    return out


def _in_story(doc: m.Document, node: m.Node) -> bool:
    parent = doc.parent_of(node)
    while parent is not None and not isinstance(parent, m.Document):
        if isinstance(parent, m.Template):
            return False
        if parent is doc.story:
            return True
        parent = doc.parent_of(parent)
    return False


def _under(path: str, prefix: str) -> bool:
    return path == prefix or path.startswith(prefix + "/")


def _innermost(path: str, branch_paths: list[str]) -> str | None:
    hits = [p for p in branch_paths if _under(path, p)]
    return max(hits, key=len) if hits else None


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
    moves = [(mv, _innermost(mv.path, branch_paths) or MAIN) for mv in timeline.moves]
    spans = container_spans(doc, shown_events, timing)
    shown_lanes = {lane for _mv, lane in moves}
    lanes: list[Lane] = []
    for excl, epath, child, bpath in branches:
        if _under(bpath, "/fml/story") and bpath not in shown_lanes:   # a branch not taken
            alt = [e for e in shown_events if e[0] != excl.ev_name] + [(excl.ev_name, child.ev_val, 0.0)]
            try:
                other = resolve(doc, events=alt, timing=timing)
                other_spans = container_spans(doc, alt, timing)
            except Exception:  # noqa: BLE001 - a branch that cannot be laid out is drawn empty
                other, other_spans = None, []
            if other is not None:
                firsts = {}
                for mv in other.moves:
                    if _innermost(mv.path, branch_paths) == bpath:
                        firsts.setdefault(mv.path, []).append(mv)
                first_round = min((ms[0].start_ms for ms in firsts.values()), default=0.0)
                end_round = next((sp.end_ms for sp in other_spans if sp.path == bpath),
                                 min((ms[0].end_ms for ms in firsts.values()), default=0.0))
                moves += [(mv, bpath) for ms in firsts.values() for mv in ms
                          if mv.start_ms < end_round or mv is ms[0]]
                spans += [sp for sp in other_spans if _under(sp.path, bpath)
                          and sp.start_ms >= first_round and sp.start_ms < end_round]
        taken = any(_under(p, bpath) for p in real_paths)
        state = "taken" if taken else "not taken"
        if waiting and not taken and waiting["event"] == excl.ev_name:
            state = "waiting"
        lanes.append(Lane(bpath, f"{excl.ev_name} = {child.ev_val}", epath, bpath, excl.ev_name,
                          child.ev_val, state, child))

    blocks, seen = [], {}
    for mv, lane in sorted(moves, key=lambda x: x[0].start_ms):
        it = seen.get((mv.path, lane), 0)
        seen[(mv.path, lane)] = it + 1
        try:
            node = find(doc, mv.path)
        except Exception:  # noqa: BLE001
            node = mv.node
        own = isinstance(node, m.Move) and node.TAG == mv.kind
        label = label_of(mv.node if mv.node is not None and not own else node)
        blocks.append(Block(f"{mv.path}#{it}", mv.kind, TRACK_OF[mv.kind], lane, mv.start_ms,
                            mv.end_ms, label, mv.path, node, it, own))

    duration = timeline.duration_ms
    groups, sections = _groups(spans, branch_paths, duration)
    return Layout(blocks, groups, sections, lanes, duration, real.fps, real.pending, real.duration_ms)


def _groups(spans, branch_paths, duration):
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
        lane = _innermost(span.path, branch_paths) or MAIN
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

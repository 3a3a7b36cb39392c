"""Adding blocks from the palette: a new move (or a behaviour recalling a template) dropped at a
time on a lane becomes an edit of the document that places it there.

Where it goes: into the innermost plain `par` on that lane that is playing at that time (with
`begin` = the time after the par starts); in an `excl` branch, into the branch (a single move
branch is wrapped in a par first); elsewhere in an act, the act's content is put in a par beside
the new block (`<par><seq>old content</seq>NEW</par>`, which plays the old content exactly as
before); past the end of the story, into the last act the same way, or a new act when there is none.
"""
from __future__ import annotations

from core.authoring.block_edits import fmt_ms
from core.authoring.commands import ReplaceNode, SetChildren
from core.authoring.layout import MAIN, Layout
from core.commands import Command
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.edits import AddNode
from core.fml.templates import clone, placeholders

KINDS = ("talk", "expr", "hdmv", "fap", "nop")
KIND_OF_TRACK = {"speech": "talk", "expression": "expr", "head": "hdmv", "fap": "fap"}
TITLES = {"talk": "Talk", "expr": "Expression", "hdmv": "Head movement", "fap": "FAP", "nop": "Pause"}


def new_move(kind: str) -> m.Move:
    """A move with sensible defaults, ready to drop."""
    if kind == "talk":
        return m.Talk(text="Hello")
    if kind == "expr":
        return m.Expr(type="smile", val="80", duration="1000")
    if kind == "hdmv":
        return m.Hdmv(type="yaw", val="20", duration="1000")
    if kind == "fap":
        return m.Fap(type="3", val="200", duration="500")
    if kind == "nop":
        return m.Nop(duration="500")
    raise ShowFaceError(f"no such block {kind!r}", hint="use one of " + ", ".join(KINDS))


def new_behaviour(doc: m.Document, template: str) -> m.Behaviour:
    """A behaviour for `template`, its parameters copied from another use or set to "50"."""
    tmpl = doc.model.templates.get(template)
    if tmpl is None:
        raise ShowFaceError(f"the model has no template {template!r}")
    used = next((n for n in doc.walk() if isinstance(n, m.Behaviour) and n.name == template), None)
    params = {p: (used.params.get(p, "50") if used else "50") for p in sorted(placeholders(tmpl))}
    return m.Behaviour(name=template, params=params)


def _timed(node: m.Node, offset_ms: float) -> m.Node:
    """The node starting `offset_ms` after its origin (a behaviour has no begin: wrap it)."""
    offset = fmt_ms(max(0.0, offset_ms)) if round(offset_ms) > 0 else None
    if isinstance(node, m.Behaviour):
        return m.Seq(begin=offset, children=[node]) if offset else node
    node.begin = offset
    return node


def _beside(doc: m.Document, holder: m.Node, start_ms: float, node: m.Node, t_ms: float) -> Command:
    """Add `node` at t to `holder` (an act, seq or single-move branch) starting at start_ms."""
    placed = _timed(node, t_ms - start_ms)
    if isinstance(holder, m.Par):
        return AddNode(doc, holder, placed)
    if isinstance(holder, (m.Act, m.Seq)):
        if not holder.children:
            return SetChildren(doc, holder, [m.Par(children=[placed])], f"add <{node.TAG}>")
        inner = m.Seq(children=list(holder.children))
        return SetChildren(doc, holder, [m.Par(children=[inner, placed])], f"add <{node.TAG}>")
    if isinstance(holder, m.Move) or isinstance(holder, (m.Excl, m.Behaviour)):
        moved = clone(holder)
        moved.ev_val = None
        par = m.Par(ev_val=holder.ev_val, children=[moved, placed])
        return ReplaceNode(doc, holder, [par], f"add <{node.TAG}>")
    raise ShowFaceError(f"cannot add a block to <{holder.TAG}>")


def _plain_par(node) -> bool:
    return isinstance(node, m.Par) and node.repeat in (None, "1")


def add_block(doc: m.Document, lay: Layout, node: m.Node, t_ms: float, lane: str = MAIN) -> Command:
    """The command that puts `node` (from new_move / new_behaviour) at t_ms on `lane`."""
    t_ms = max(0.0, float(t_ms))
    if lane != MAIN:
        info = lay.lane(lane)
        if info is None:
            raise ShowFaceError(f"no lane {lane!r} on the timeline")
        branch = info.node
        starts = [b.start_ms for b in lay.blocks if b.lane == lane]
        starts += [g.start_ms for g in lay.groups if g.path == info.branch_path]
        start = min(starts) if starts else t_ms
        return _beside(doc, branch, start, node, max(t_ms, start))
    pars = [g for g in lay.groups if g.lane == MAIN and _plain_par(g.node)
            and g.start_ms <= t_ms <= g.end_ms]
    if pars:
        par = max(pars, key=lambda g: (g.depth, g.start_ms))
        return AddNode(doc, par.node, _timed(node, t_ms - par.start_ms))
    for section in lay.sections:
        if section.start_ms <= t_ms < section.end_ms:
            return _beside(doc, section.node, section.start_ms, node, t_ms)
    if lay.sections:
        last = lay.sections[-1]
        only = last.node.children[0] if len(last.node.children) == 1 else None
        if _plain_par(only):
            group = next((g for g in lay.groups if g.node is only), None)
            start = group.start_ms if group else last.start_ms
            return AddNode(doc, only, _timed(node, t_ms - start))
        return _beside(doc, last.node, last.start_ms, node, t_ms)
    return AddNode(doc, doc.story, m.Act(children=[m.Par(children=[_timed(node, t_ms)])]))


def _par_at(lay: Layout, t_ms: float, lane: str):
    """The plain par a block dropped at t on `lane` goes into, and when it starts; else None."""
    if lane != MAIN:
        info = lay.lane(lane)
        if info is None or not _plain_par(info.node):
            return None
        group = next((g for g in lay.groups if g.node is info.node), None)
        return (info.node, group.start_ms) if group else None
    pars = [g for g in lay.groups if g.lane == MAIN and _plain_par(g.node)
            and g.start_ms <= t_ms <= g.end_ms]
    if not pars:
        return None
    par = max(pars, key=lambda g: (g.depth, g.start_ms))
    return par.node, par.start_ms


def move_to_lane(doc: m.Document, lay: Layout, block, t_ms: float, lane: str) -> Command:
    """Drag a block onto another lane (into an excl branch, or out of one): it moves into the
    par playing there, starting at t."""
    from core.authoring.block_edits import _editable
    from core.authoring.commands import Batch
    from core.fml.edits import MoveNode, SetAttribute
    node = _editable(block)
    target = _par_at(lay, t_ms, lane)
    if target is None:
        raise ShowFaceError("drop it where a <par> plays: that lane has none at this time",
                            hint="a branch of a single move takes no second one; make it a par in the XML")
    par, start = target
    if any(c is node for c in par.children):
        raise ShowFaceError("the block is already there")
    commands: list[Command] = [MoveNode(doc, node, par)]
    offset = round(max(0.0, t_ms - start))
    commands.append(SetAttribute(doc, node, "begin", str(int(offset)) if offset else None))
    for name in ("end", "ev_val"):
        if getattr(node, name) is not None:
            commands.append(SetAttribute(doc, node, name, None))
    return Batch(f"move <{node.TAG}> to another lane", commands)


def add_act(doc: m.Document) -> Command:
    """A new, empty act at the end of the story (with a par to drop blocks into)."""
    return AddNode(doc, doc.story, m.Act(children=[m.Par()]))

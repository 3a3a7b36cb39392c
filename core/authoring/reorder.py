"""Dragging a block (or a group) past its neighbours reorders them, and dropping it on a
container's bar puts it into that container.

In a `seq` (and an act, which plays its content one after another) a child's place in the list
is its time: a block dragged so that its leading edge passes a sibling's middle changes places
with it (a MoveNode) instead of getting a larger `begin`. Its own `begin` (the pause before it) goes
with it. A small drag that passes no neighbour still changes `begin` (block_edits.move_node).
Dropped on a seq's bar, a block joins that seq at the place its time falls; on a par's bar it
starts at the drop time after the par starts (SMIL: a par's children start together).
"""
from __future__ import annotations

from core.authoring.block_edits import _editable, fmt_ms, move_node
from core.authoring.commands import Batch
from core.authoring.layout import Block, Group, Layout
from core.commands import Command
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.edits import MoveNode, SetAttribute, _index_of

ORDERED = (m.Seq, m.Act)     # containers whose children play one after another


def span_of(lay: Layout, node: m.Node) -> tuple[float, float] | None:
    """Where `node` first plays on the timeline (its first round when repeated), or None."""
    spans = [(b.start_ms, b.end_ms) for b in lay.blocks if b.node is node]
    spans += [(g.start_ms, g.end_ms) for g in lay.groups if g.node is node]
    spans += [(s.start_ms, s.end_ms) for s in lay.sections if s.node is node]
    return min(spans) if spans else None


def insertion_index(lay: Layout, children: list[m.Node], node: m.Node | None, t_ms: float) -> int:
    """The index (counted without `node`) a child whose middle is at t_ms takes among
    `children`: after every sibling whose middle is earlier. A sibling not drawn (no span)
    keeps its place after the one before it."""
    index, last_mid = 0, -1.0
    for child in children:
        if child is node:
            continue
        span = span_of(lay, child)
        mid = last_mid if span is None else (span[0] + span[1]) / 2
        last_mid = mid
        if mid < t_ms:
            index += 1
        else:
            break
    return index


def _label(node: m.Node) -> str:
    from core.authoring.layout import label_of
    text = label_of(node)
    return text if len(text) <= 24 else text[:23] + "…"


def _new_place(doc: m.Document, lay: Layout, node: m.Node, start_ms: float, new_start_ms: float,
               new_end_ms: float):
    """(parent, new index, the siblings without node) when the drag changes node's place."""
    parent = doc.parent_of(node)
    if not isinstance(parent, ORDERED):
        return None
    old = _index_of(parent.children, node)
    # siblings are placed by their first round: so is the dragged one (a later round of a
    # repeat is dragged by as much)
    delta, length = new_start_ms - start_ms, new_end_ms - new_start_ms
    first = span_of(lay, node)
    new_start_ms = (first[0] if first else start_ms) + delta
    # the leading edge decides, as in a list: dragged earlier its start, later its end must pass
    # a sibling's middle (a long block can pass a short one either way)
    lead = new_start_ms if delta < 0 else new_start_ms + length
    new = insertion_index(lay, parent.children, node, lead)
    if new == old:
        return None
    return parent, new, [c for c in parent.children if c is not node]


def reorder_hint(doc: m.Document, lay: Layout, node: m.Node, start_ms: float, new_start_ms: float,
                 new_end_ms: float) -> tuple[str, float] | None:
    """While dragging: what letting go here would do ("before 'Hello'") and the time of the
    place it would go to (the start of the sibling it goes before, or the end of the last)."""
    found = _new_place(doc, lay, node, start_ms, new_start_ms, new_end_ms)
    if found is None:
        return None
    _parent, new, others = found
    if new < len(others):
        span = span_of(lay, others[new])
        return f"before {_label(others[new])!r}", span[0] if span else new_start_ms
    span = span_of(lay, others[-1])
    return f"after {_label(others[-1])!r}", span[1] if span else new_end_ms


def reorder(doc: m.Document, lay: Layout, node: m.Node, start_ms: float, new_start_ms: float,
            new_end_ms: float) -> Command | None:
    """A MoveNode when the dragged node's leading edge passes a sibling in its seq or act; None
    when it stays in its place (or its parent does not play its children in order)."""
    found = _new_place(doc, lay, node, start_ms, new_start_ms, new_end_ms)
    if found is None:
        return None
    parent, new, _others = found
    where, _t = reorder_hint(doc, lay, node, start_ms, new_start_ms, new_end_ms)
    command = MoveNode(doc, node, parent, new)
    command.label = f"move <{node.TAG}> {where}"
    return command


def drop_block(doc: m.Document, lay: Layout, block: Block, new_start_ms: float) -> Command | None:
    """What dragging a block sideways to new_start_ms does: reorder it in its seq when it passes
    a neighbour, else shift its begin."""
    node = _editable(block)
    new_end = new_start_ms + block.end_ms - block.start_ms
    return reorder(doc, lay, node, block.start_ms, new_start_ms, new_end) or \
        move_node(doc, node, block.start_ms, new_start_ms)


def drop_group(doc: m.Document, lay: Layout, group: Group, new_start_ms: float) -> Command | None:
    """The same for a seq, par or excl dragged sideways (a repeated one by its first round)."""
    span = span_of(lay, group.node) or (group.start_ms, group.end_ms)
    length = span[1] - span[0]
    return reorder(doc, lay, group.node, group.start_ms, new_start_ms, new_start_ms + length) or \
        move_node(doc, group.node, group.start_ms, new_start_ms)


def move_into(doc: m.Document, lay: Layout, block: Block, target: Group, t_ms: float) -> Command:
    """Drop a block on a container's bar: into a seq at the place t_ms falls, into a par
    starting at t_ms. The block's begin, end and ev_val belonged to its old place: they go."""
    node = _editable(block)
    holder = target.node
    if isinstance(holder, m.Behaviour):
        raise ShowFaceError("a behaviour plays its template: drop the block beside it, or edit "
                            "the template in the Templates panel")
    if isinstance(holder, m.Excl):
        raise ShowFaceError("an excl holds branches: drop the block on a branch's lane instead")
    parent = doc.parent_of(node)
    length = block.end_ms - block.start_ms
    if parent is holder:
        if isinstance(holder, m.Seq):
            return reorder(doc, lay, node, block.start_ms, t_ms, t_ms + length) or \
                _refuse("the block is already there")
        return move_node(doc, node, block.start_ms, t_ms) or _refuse("the block is already there")
    commands: list[Command] = []
    if isinstance(holder, m.Seq):
        index = insertion_index(lay, holder.children, node, t_ms + length / 2)
        commands.append(MoveNode(doc, node, holder, index))
        reset = ("begin", "end", "ev_val")
    else:
        commands.append(MoveNode(doc, node, holder))
        offset = round(max(0.0, t_ms - target.start_ms))
        if offset or node.begin is not None:
            commands.append(SetAttribute(doc, node, "begin", fmt_ms(offset) if offset else None))
        reset = ("end", "ev_val")
    commands += [SetAttribute(doc, node, name, None) for name in reset
                 if getattr(node, name, None) is not None]
    return Batch(f"move <{node.TAG}> into <{holder.TAG}>", commands)


def _refuse(message: str):
    raise ShowFaceError(message)

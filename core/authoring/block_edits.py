"""What dragging, resizing, splitting and deleting a timeline block does to the document.

Each function takes the block's current place (from the layout) and the new time the user
dropped it at, and returns one undoable command (or None when nothing would change). Times
written back are whole milliseconds. The SMIL rules decide the attribute: `begin` is an offset
from the block's origin (its previous sibling's end in a seq, its container's start in a par),
`end` counts from that origin, `duration` from the block's own start — so moving a block keeps
an `end` attribute in step, and resizing a talk sets its duration (its speech is stretched).
"""
from __future__ import annotations

from core.authoring.commands import Batch, ReplaceNode
from core.authoring.layout import Block
from core.commands import Command
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml import values as v
from core.fml.edits import RemoveNode, SetAttribute, SetTalkText
from core.fml.templates import clone

MIN_MS = 1.0


def ms_attr(node: m.Node, name: str) -> float | None:
    text = getattr(node, name, None)
    return None if text is None else v.clock_ms(text)


def fmt_ms(ms: float) -> str:
    return str(int(round(ms)))


def _editable(block: Block) -> m.Node:
    if not block.editable:
        raise ShowFaceError(f"this {block.kind} comes from a template; edit the behaviour "
                            "(or the template in the XML) instead")
    return block.node


def move_node(doc: m.Document, node: m.Node, start_ms: float, new_start_ms: float) -> Command | None:
    """Move a move or container that starts at `start_ms` so that it starts at `new_start_ms`
    (as near as its begin >= 0 allows)."""
    begin = ms_attr(node, "begin") or 0.0
    origin = start_ms - begin
    new_begin = max(0.0, round(new_start_ms - origin))
    if new_begin == round(begin):
        return None
    commands: list[Command] = [SetAttribute(doc, node, "begin", fmt_ms(new_begin) if new_begin
                                            or node.begin is not None else None)]
    end = ms_attr(node, "end")
    if end is not None:
        commands.append(SetAttribute(doc, node, "end", fmt_ms(max(new_begin, end + new_begin - begin))))
    return Batch(f"move <{node.TAG}>", commands)


def move_block(doc: m.Document, block: Block, new_start_ms: float) -> Command | None:
    return move_node(doc, _editable(block), block.start_ms, new_start_ms)


def resize_block(doc: m.Document, block: Block, edge: str, t_ms: float) -> Command | None:
    """Drag the block's "start" or "end" edge to t_ms; the other edge stays where it is."""
    node = _editable(block)
    begin = ms_attr(node, "begin") or 0.0
    origin = block.start_ms - begin
    commands: list[Command] = []
    if edge == "end":
        new_end = max(block.start_ms + MIN_MS, t_ms)
        if round(new_end) == round(block.end_ms):
            return None
        if node.end is not None:
            commands.append(SetAttribute(doc, node, "end", fmt_ms(new_end - origin)))
        else:
            commands.append(SetAttribute(doc, node, "duration", fmt_ms(new_end - block.start_ms)))
    elif edge == "start":
        new_start = min(t_ms, block.end_ms - MIN_MS)
        new_begin = max(0.0, round(new_start - origin))
        if new_begin == round(begin):
            return None
        commands.append(SetAttribute(doc, node, "begin", fmt_ms(new_begin)))
        if node.end is None:
            commands.append(SetAttribute(doc, node, "duration",
                                         fmt_ms(block.end_ms - (origin + new_begin))))
    else:
        raise ValueError(f"edge is 'start' or 'end', not {edge!r}")
    what = "stretch talk" if isinstance(node, m.Talk) else f"resize <{node.TAG}>"
    return Batch(what, commands)


def split_text(text: str, fraction: float) -> tuple[str, str]:
    """Split at the word boundary nearest `fraction` of the letters."""
    words = text.split()
    if len(words) < 2:
        raise ShowFaceError("a talk of one word cannot be split")
    total = sum(len(w) for w in words)
    best, acc, best_k = None, 0, 1
    for k in range(1, len(words)):
        acc += len(words[k - 1])
        d = abs(acc / total - fraction)
        if best is None or d < best:
            best, best_k = d, k
    return " ".join(words[:best_k]), " ".join(words[best_k:])


def split_block(doc: m.Document, block: Block, t_ms: float) -> Command:
    """Cut a move in two at t: the same move twice (a talk's words divided between the two)."""
    node = _editable(block)
    if not block.start_ms < t_ms < block.end_ms:
        raise ShowFaceError("split inside the block: the time is outside it")
    fraction = (t_ms - block.start_ms) / (block.end_ms - block.start_ms)
    first, second = clone(node), clone(node)
    second.begin = second.ev_val = None
    first.end = second.end = None
    timed = not isinstance(node, m.Talk) or node.duration is not None or node.end is not None
    if timed:
        first.duration = fmt_ms(t_ms - block.start_ms)
        second.duration = fmt_ms(block.end_ms - t_ms)
    if isinstance(node, m.Talk):
        first.text, second.text = split_text(node.text, fraction)
    parent = doc.parent_of(node)
    if isinstance(parent, (m.Par, m.Excl)):   # children start together: keep the two in a seq
        seq = m.Seq(begin=node.begin, ev_val=node.ev_val, children=[first, second])
        first.begin = first.ev_val = None
        return ReplaceNode(doc, node, [seq], f"split <{node.TAG}>")
    return ReplaceNode(doc, node, [first, second], f"split <{node.TAG}>")


def delete_block(doc: m.Document, block: Block) -> Command:
    return RemoveNode(doc, _editable(block))


def set_text(doc: m.Document, block: Block, text: str) -> Command:
    node = _editable(block)
    if not isinstance(node, m.Talk):
        raise ShowFaceError(f"a <{node.TAG}> has no text")
    return SetTalkText(doc, node, text)


def set_repeat(doc: m.Document, node: m.Node, value: str | None) -> Command:
    value = value.strip() if value else None
    return SetAttribute(doc, node, "repeat", None if value in (None, "", "1") else value)


def resize_group(doc: m.Document, group, new_end_ms: float) -> Command | None:
    """Drag a container's end: its `duration` (one round's length: the whole divided by a
    numeric repeat) or, when it has one, its `end`. Moves inside are never cut (SMIL)."""
    node = group.node
    if isinstance(node, m.Behaviour):
        raise ShowFaceError("a behaviour lasts as long as its template's content")
    count = v.repeat_count(node.repeat or "1")
    if count is None or count < 1:
        raise ShowFaceError(f"<{node.TAG} repeat=\"{node.repeat}\"> has no fixed length; set "
                            "its duration in the properties instead")
    new_end = max(group.start_ms + MIN_MS, new_end_ms)
    if round(new_end) == round(group.end_ms):
        return None
    if node.end is not None:
        origin = group.start_ms - (ms_attr(node, "begin") or 0.0)
        return SetAttribute(doc, node, "end", fmt_ms(new_end - origin))
    return SetAttribute(doc, node, "duration", fmt_ms((new_end - group.start_ms) / count))

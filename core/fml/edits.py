"""Editing a loaded or playing document (thesis §3.7.3, the DOM use): every edit is a Command.

Each command checks its edit before changing anything (raising ShowFaceError), does it, tells
the document's listeners (`Document.changed`) and undoes exactly what it did. Nodes are held by
identity, so a command stays valid while other edits move things around it.
"""
from __future__ import annotations

import re

from core.commands import Command
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml import values as v
from core.fml.templates import PLACEHOLDER

Parent = m.Node | m.Document


def _index_of(children: list, node: m.Node) -> int:
    for i, child in enumerate(children):
        if child is node:
            return i
    raise ShowFaceError(f"<{node.TAG}> is not in this document")


def _check_child(parent: Parent, node: m.Node) -> None:
    allowed = m.ALLOWED_CHILDREN.get(type(parent), ())
    if not isinstance(parent, m.Node) or type(node) not in allowed:
        raise ShowFaceError(f"<{node.TAG}> cannot go into <{parent.TAG}>",
                            hint="allowed: " + ", ".join(f"<{c.TAG}>" for c in allowed))


def _inside_template(doc: m.Document, node: m.Node) -> bool:
    parent = doc.parent_of(node)
    while parent is not None and not isinstance(parent, m.Document):
        if isinstance(parent, m.Template):
            return True
        parent = doc.parent_of(parent)
    return False


_VALIDATORS = {
    "begin": v.clock_ms, "duration": v.clock_ms, "end": v.clock_ms,
    ("expr", "type"): v.expr_type, ("expr", "val"): v.expr_val,
    ("hdmv", "type"): v.head_axis, ("hdmv", "val"): v.head_val,
    ("fap", "type"): v.fap_number, ("fap", "val"): lambda t: v.number(t, "fap value"),
    ("range", "type"): v.range_type, ("range", "val"): lambda t: v.number(t, "range"),
}


def check_attribute(node: m.Node, name: str, value: str, in_template: bool = False) -> None:
    """Raise ShowFaceError when `value` cannot be attribute `name` of `node`."""
    is_param = isinstance(node, m.Behaviour) and name not in node.ATTRS
    if name not in node.ATTRS and not is_param:
        raise ShowFaceError(f"<{node.TAG}> has no attribute {name!r}",
                            hint="allowed: " + (", ".join(node.ATTRS) or "none"))
    if is_param and not re.fullmatch(r"[A-Za-z_][\w\-]*", name):
        raise ShowFaceError(f"{name!r} is not a parameter name")
    if in_template and PLACEHOLDER.search(value):
        return
    reader = _VALIDATORS.get((node.TAG, name)) or _VALIDATORS.get(name)
    try:
        if reader:
            reader(value)
        if name == "repeat" and v.repeat_count(value) is not None and v.repeat_count(value) < 0:
            raise ValueError("a numeric repeat is >= 0")
    except ValueError as exc:
        raise ShowFaceError(f"<{node.TAG} {name}>: {exc}") from None


class _Edit(Command):
    def __init__(self, doc: m.Document):
        self.doc = doc

    def _changed(self) -> None:
        self.doc.changed(self.label)


class AddNode(_Edit):
    def __init__(self, doc: m.Document, parent: Parent, node: m.Node, index: int | None = None):
        super().__init__(doc)
        _check_child(parent, node)
        self.parent, self.node = parent, node
        self.index = len(parent.children) if index is None else index
        self.label = f"add <{node.TAG}>"

    def do(self) -> None:
        self.parent.children.insert(self.index, self.node)
        self._changed()

    def undo(self) -> None:
        del self.parent.children[_index_of(self.parent.children, self.node)]
        self._changed()


class RemoveNode(_Edit):
    def __init__(self, doc: m.Document, node: m.Node):
        super().__init__(doc)
        parent = doc.parent_of(node)
        if parent is None or isinstance(parent, m.Document):
            raise ShowFaceError(f"<{node.TAG}> cannot be removed (it is not inside a container)")
        self.parent, self.node = parent, node
        self.index = _index_of(parent.children, node)
        self.label = f"remove <{node.TAG}>"

    def do(self) -> None:
        self.index = _index_of(self.parent.children, self.node)
        del self.parent.children[self.index]
        self._changed()

    def undo(self) -> None:
        self.parent.children.insert(self.index, self.node)
        self._changed()


class MoveNode(_Edit):
    """Move a node to `new_parent` at `index` (counted after taking it out of its place)."""

    def __init__(self, doc: m.Document, node: m.Node, new_parent: m.Node, index: int | None = None):
        super().__init__(doc)
        _check_child(new_parent, node)
        ancestor = new_parent
        while ancestor is not None and not isinstance(ancestor, m.Document):
            if ancestor is node:
                raise ShowFaceError(f"<{node.TAG}> cannot move into itself")
            ancestor = doc.parent_of(ancestor)
        self.old_parent = doc.parent_of(node)
        if self.old_parent is None or isinstance(self.old_parent, m.Document):
            raise ShowFaceError(f"<{node.TAG}> cannot be moved")
        self.node, self.new_parent, self.index = node, new_parent, index
        self.old_index = _index_of(self.old_parent.children, node)
        self.label = f"move <{node.TAG}>"

    def do(self) -> None:
        self.old_index = _index_of(self.old_parent.children, self.node)
        del self.old_parent.children[self.old_index]
        index = len(self.new_parent.children) if self.index is None else self.index
        self.new_parent.children.insert(index, self.node)
        self._changed()

    def undo(self) -> None:
        del self.new_parent.children[_index_of(self.new_parent.children, self.node)]
        self.old_parent.children.insert(self.old_index, self.node)
        self._changed()


class SetAttribute(_Edit):
    """Set an attribute (a behaviour's parameter too); `value=None` removes it."""

    def __init__(self, doc: m.Document, node: m.Node, name: str, value: str | None):
        super().__init__(doc)
        if value is None:
            if name in node.REQUIRED:
                raise ShowFaceError(f"<{node.TAG}> needs its {name!r} attribute; it cannot be removed")
        else:
            check_attribute(node, name, value, _inside_template(doc, node))
        self.node, self.name, self.value = node, name, value
        self.old = self._get()
        self.label = f"set {name} on <{node.TAG}>" if value is not None else f"remove {name}"

    def _is_param(self) -> bool:
        return isinstance(self.node, m.Behaviour) and self.name not in self.node.ATTRS

    def _get(self) -> str | None:
        return self.node.params.get(self.name) if self._is_param() else getattr(self.node, self.name, None)

    def _set(self, value: str | None) -> None:
        if self._is_param():
            if value is None:
                self.node.params.pop(self.name, None)
            else:
                self.node.params[self.name] = value
        else:
            setattr(self.node, self.name, value)

    def do(self) -> None:
        self._set(self.value)
        self._changed()

    def undo(self) -> None:
        self._set(self.old)
        self._changed()


class RemoveAttribute(SetAttribute):
    def __init__(self, doc: m.Document, node: m.Node, name: str):
        super().__init__(doc, node, name, None)


class SetTalkText(_Edit):
    def __init__(self, doc: m.Document, talk: m.Talk, text: str):
        super().__init__(doc)
        text = " ".join(text.split())
        if not text:
            raise ShowFaceError("a talk needs some text to speak")
        self.talk, self.text, self.old = talk, text, talk.text
        self.label = "edit talk text"

    def do(self) -> None:
        self.talk.text = self.text
        self._changed()

    def undo(self) -> None:
        self.talk.text = self.old
        self._changed()


def find(doc: m.Document, path: str) -> m.Node:
    """The node at a path such as /fml/story/act[2]/par/talk (as in Timeline moves). A path
    that goes on inside a behaviour's template gives the behaviour."""
    parts = [p for p in path.split("/") if p]
    if not parts or parts[0] != "fml":
        raise ShowFaceError(f"bad FML path {path!r}: it starts with /fml")
    node: Parent = doc
    for part in parts[1:]:
        if isinstance(node, m.Behaviour):
            return node
        mt = re.fullmatch(r"([a-z_]+)(?:\[(\d+)\])?", part)
        if not mt:
            raise ShowFaceError(f"bad step {part!r} in FML path {path!r}")
        same = [c for c in node.children if c.TAG == mt.group(1)]
        k = int(mt.group(2) or 1) - 1
        if not 0 <= k < len(same):
            raise ShowFaceError(f"no {part} in {path!r}")
        node = same[k]
    return node


def path_of(doc: m.Document, node: m.Node) -> str:
    steps = []
    while not isinstance(node, m.Document):
        parent = doc.parent_of(node)
        if parent is None:
            raise ShowFaceError(f"<{node.TAG}> is not in this document")
        same = [c for c in parent.children if c.TAG == node.TAG]
        steps.append(node.TAG + (f"[{_index_of(same, node) + 1}]" if len(same) > 1 else ""))
        node = parent
    return "/fml/" + "/".join(reversed(steps))

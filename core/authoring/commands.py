"""Edit commands the timeline needs beyond core.fml.edits: several edits as one undo step,
replacing a node by others (split, wrap), and replacing a whole document's content (the XML
view). Like core.fml.edits, each tells the document's listeners after doing or undoing."""
from __future__ import annotations

from core.commands import Command
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.edits import _check_child, _index_of


class Batch(Command):
    """Commands done in order and undone in reverse: one step on the undo stack."""

    def __init__(self, label: str, commands: list[Command]):
        if not commands:
            raise ShowFaceError("nothing to do")
        self.label, self.commands = label, list(commands)

    def do(self) -> None:
        self._quietly([c.do for c in self.commands])

    def undo(self) -> None:
        self._quietly([c.undo for c in reversed(self.commands)])

    def _quietly(self, steps) -> None:
        """Listeners hear once, after the last step: a step between may leave a story that does
        not resolve (a template renamed before its behaviours are)."""
        doc = next((c.doc for c in self.commands if isinstance(getattr(c, "doc", None), m.Document)),
                   None)
        if doc is None:
            for step in steps:
                step()
            return
        listeners, doc._listeners = doc._listeners, []
        try:
            for step in steps:
                step()
        finally:
            doc._listeners = listeners
        doc.changed(self.label)


class ReplaceNode(Command):
    """Put `new` nodes where `old` is, in the same parent (split a move, wrap it in a group)."""

    def __init__(self, doc: m.Document, old: m.Node, new: list[m.Node], label: str = "replace"):
        parent = doc.parent_of(old)
        if parent is None or isinstance(parent, m.Document):
            raise ShowFaceError(f"<{old.TAG}> cannot be replaced")
        for node in new:
            _check_child(parent, node)
        self.doc, self.parent, self.old, self.new, self.label = doc, parent, old, list(new), label

    def do(self) -> None:
        i = _index_of(self.parent.children, self.old)
        self.parent.children[i:i + 1] = self.new
        self.doc.changed(self.label)

    def undo(self) -> None:
        i = _index_of(self.parent.children, self.new[0])
        self.parent.children[i:i + len(self.new)] = [self.old]
        self.doc.changed(self.label)


class ReplaceContent(Command):
    """Give `doc` the model and story of `other` (a parsed new text); undo gives the old back.
    The Document object stays the same, so players and views listening to it follow."""

    def __init__(self, doc: m.Document, other: m.Document, label: str = "edit XML"):
        self.doc, self.label = doc, label
        self.new = (other.model, other.story)
        self.old = (doc.model, doc.story)

    def _put(self, parts) -> None:
        self.doc.model, self.doc.story = parts
        self.doc.changed(self.label)

    def do(self) -> None:
        self._put(self.new)

    def undo(self) -> None:
        self._put(self.old)


class SetChildren(Command):
    """Give a container or act a new list of children (wrapping its content in a group)."""

    def __init__(self, doc: m.Document, node: m.Node, children: list[m.Node], label: str = "regroup"):
        for child in children:
            _check_child(node, child)
        self.doc, self.node, self.label = doc, node, label
        self.new, self.old = list(children), list(node.children)

    def do(self) -> None:
        self.node.children[:] = self.new
        self.doc.changed(self.label)

    def undo(self) -> None:
        self.node.children[:] = self.old
        self.doc.changed(self.label)

"""One generic QUndoCommand over core Commands (STYLE.md): the studio never edits the model
itself, it pushes a core Command through `push` and the QUndoStack does/undoes it."""
from __future__ import annotations

from PySide6.QtGui import QUndoCommand, QUndoStack

from core.commands import Command

_MERGE_ID = 1  # every adapter may merge; the core command decides whether it does


class CoreCommand(QUndoCommand):
    def __init__(self, command: Command):
        super().__init__(command.label)
        self.command = command

    def redo(self) -> None:  # Qt calls redo() when the command is pushed: that is `do`
        self.command.do()

    def undo(self) -> None:
        self.command.undo()

    def id(self) -> int:
        return _MERGE_ID

    def mergeWith(self, other: QUndoCommand) -> bool:
        return isinstance(other, CoreCommand) and self.command.merge_with(other.command)


def push(stack: QUndoStack, command: Command) -> None:
    stack.push(CoreCommand(command))

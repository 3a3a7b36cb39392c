"""Every change to a document is a command (glue's rule, STYLE.md): `do`, `undo` and a label.

The studio wraps these in one generic QUndoCommand adapter; tests drive them with plain pytest.
Commands never touch the GUI; they change a model object and can be undone exactly.
"""
from __future__ import annotations

import abc


class Command(abc.ABC):
    label: str = "edit"

    @abc.abstractmethod
    def do(self) -> None:
        """Apply the change (also used for redo)."""

    @abc.abstractmethod
    def undo(self) -> None:
        """Revert exactly what do() changed."""

    def merge_with(self, other: "Command") -> bool:  # noqa: ARG002 - default: never merge
        """Absorb a following command of the same kind (e.g. successive drags); True if merged."""
        return False


class CommandStack:
    """A plain undo stack for scripts and tests (the studio uses QUndoStack instead)."""

    def __init__(self) -> None:
        self._done: list[Command] = []
        self._undone: list[Command] = []

    def push(self, command: Command) -> None:
        command.do()
        self._done.append(command)
        self._undone.clear()

    def undo(self) -> bool:
        if not self._done:
            return False
        command = self._done.pop()
        command.undo()
        self._undone.append(command)
        return True

    def redo(self) -> bool:
        if not self._undone:
            return False
        command = self._undone.pop()
        command.do()
        self._done.append(command)
        return True

    @property
    def can_undo(self) -> bool:
        return bool(self._done)

    @property
    def can_redo(self) -> bool:
        return bool(self._undone)

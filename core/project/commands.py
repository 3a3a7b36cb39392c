"""Undoable changes to a project's structure: photos added, removed, retagged; FTFs learned.

Feature edits on one photo are in core/face/editing.py; these change the project around them.
"""
from __future__ import annotations

from core.commands import Command
from core.project.model import ModelImage, Project
from core.project.states import check_state


class AddImage(Command):
    def __init__(self, project: Project, set_name: str, image: ModelImage):
        self.project, self.set_name, self.image = project, set_name, image
        self.created_set = False
        self.label = f"import {image.id}"

    def do(self) -> None:
        names = {s.name for s in self.project.image_sets}
        self.created_set = self.set_name not in names
        self.project.image_set(self.set_name, create=True).images.append(self.image)
        self.project.events.images.emit(self.set_name)

    def undo(self) -> None:
        s = self.project.image_set(self.set_name)
        s.images.remove(self.image)
        if self.created_set:
            self.project.image_sets.remove(s)
        self.project.events.images.emit(self.set_name)


class RemoveImage(Command):
    def __init__(self, project: Project, image_id: str):
        self.project = project
        self.set = project.set_of(image_id)
        self.image = project.image(image_id)
        self.index = self.set.images.index(self.image)
        self.label = f"remove {image_id}"

    def do(self) -> None:
        self.set.images.remove(self.image)
        self.project.events.images.emit(self.set.name)

    def undo(self) -> None:
        self.set.images.insert(self.index, self.image)
        self.project.events.images.emit(self.set.name)


class SetState(Command):
    """Tag a photo with the state it shows (neutral, expr:smile, head:yaw+30, ...)."""

    def __init__(self, project: Project, image_id: str, state: str):
        self.project = project
        self.image = project.image(image_id)
        self.old, self.new = self.image.state, check_state(state)
        self.label = f"tag {image_id} {self.new}"

    def _set(self, state: str) -> None:
        self.image.state = state
        self.project.events.images.emit(self.project.set_of(self.image.id).name)

    def do(self) -> None:
        self._set(self.new)

    def undo(self) -> None:
        self._set(self.old)


class PutFtf(Command):
    """Add a learned FTF to the library, replacing one of the same name (undo restores it);
    `ftf=None` removes it."""

    def __init__(self, project: Project, name: str, ftf):
        self.project, self.name, self.new = project, name, ftf
        self.old = project.ftfs.get(name)
        self.label = f"learn FTF {name}" if ftf is not None else f"remove FTF {name}"

    def _put(self, ftf) -> None:
        if ftf is None:
            self.project.ftfs.pop(self.name, None)
            self.project.removed_ftfs.add(self.name)
        else:
            self.project.ftfs[self.name] = ftf
        self.project.events.ftfs.emit(self.name)

    def do(self) -> None:
        self._put(self.new)

    def undo(self) -> None:
        self._put(self.old)


class AddStory(Command):
    """List an FML story (a path relative to the project folder) in the project."""

    def __init__(self, project: Project, relative_path: str):
        self.project, self.path = project, relative_path
        self.label = f"add story {relative_path}"

    def do(self) -> None:
        if self.path not in self.project.stories:
            self.project.stories.append(self.path)
            self.added = True
        else:
            self.added = False
        self.project.events.stories.emit(self.path)

    def undo(self) -> None:
        if self.added:
            self.project.stories.remove(self.path)
        self.project.events.stories.emit(self.path)


class AddCharacter(Command):
    """List a character folder in the project (replacing one of the same name)."""

    def __init__(self, project: Project, ref):
        self.project, self.ref = project, ref
        self.old = list(project.characters)
        self.label = f"make character {ref.name}"

    def do(self) -> None:
        self.project.characters = [c for c in self.old if c.name != self.ref.name] + [self.ref]
        self.project.events.characters.emit(self.ref.name)

    def undo(self) -> None:
        self.project.characters = list(self.old)
        self.project.events.characters.emit(self.ref.name)

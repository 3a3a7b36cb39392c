"""Plain-Python events for the project model: the studio connects Qt widgets to these.

A tiny stand-in for psygnal: `connect`, `disconnect`, `emit`. Slots run synchronously on the
emitting thread, which for the project is always the GUI thread (workers never change it).
"""
from __future__ import annotations

from typing import Callable


class Event:
    def __init__(self) -> None:
        self._slots: list[Callable] = []

    def connect(self, slot: Callable) -> Callable:
        if slot not in self._slots:
            self._slots.append(slot)
        return slot

    def disconnect(self, slot: Callable) -> None:
        if slot in self._slots:
            self._slots.remove(slot)

    def emit(self, *args) -> None:
        for slot in list(self._slots):
            slot(*args)


class ProjectEvents:
    """Everything that can change in a project, declared in one place (napari's EmitterGroup)."""

    def __init__(self) -> None:
        self.images = Event()     # (set_name,) an image was added, removed or retagged
        self.features = Event()   # (image_id, feature_name) one line or point of one photo changed
        self.ftfs = Event()       # (ftf_name,) an FTF was learned, replaced or removed
        self.characters = Event()  # (name,) a character was made or unlisted
        self.stories = Event()    # (relative path,) a story was listed or unlisted
        self.saved = Event()      # (folder,) written to disk

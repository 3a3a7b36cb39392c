"""A document being played: its timeline kept up to date through edits and events.

The thesis's FML processor "exposes proper interface functions to allow event values to be set
in run time" (§3.5) and lets the document be modified while playing (§3.7.3). `LiveTimeline`
does both for a player or the studio: it listens to the document, re-resolves after each edit
or event setting, and tells its own listeners (plain callables) the new Timeline. Resolution is
a pure function of (document, event log), so a frame before the change looks the same after it.
"""
from __future__ import annotations

from typing import Callable

from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.events import EventLog
from core.fml.resolver import resolve
from core.fml.talk_timing import TalkTiming
from core.fml.timeline import Timeline

TimelineListener = Callable[[Timeline], None]


class LiveTimeline:
    def __init__(self, doc: m.Document, timing: TalkTiming | None = None, fps: float | None = None):
        self.doc = doc
        self.timing = timing
        self.fps = fps
        self.log = EventLog()          # settings made while playing (the model gives the start)
        self._listeners: list[TimelineListener] = []
        self.timeline = self._resolve()
        self._unsubscribe = doc.subscribe(lambda _doc, _what: self.refresh())

    def _resolve(self) -> Timeline:
        return resolve(self.doc, events=self.log, timing=self.timing, fps=self.fps)

    def subscribe(self, listener: TimelineListener) -> Callable[[], None]:
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

    def refresh(self) -> Timeline:
        """Re-resolve (after an edit); listeners hear the new timeline."""
        self.timeline = self._resolve()
        for listener in list(self._listeners):
            listener(self.timeline)
        return self.timeline

    def set_event(self, name: str, value, at_ms: float) -> Timeline:
        """The user (or the owner application) sets event `name` at story time `at_ms`."""
        if name not in self.doc.model.events:
            raise ShowFaceError(f"the story declares no event {name!r}",
                                hint="events: " + (", ".join(sorted(self.doc.model.events)) or "none"))
        self.log.set(name, value, at_ms)
        return self.refresh()

    def close(self) -> None:
        self._unsubscribe()
        self._listeners.clear()

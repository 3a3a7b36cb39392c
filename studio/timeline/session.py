"""The open story shared by the timeline, the properties panel, the XML view and the preview.

Holds the Document, the event log the user has set, the playhead time, the selection and one
core Player, made on first use (building its generator takes about a second). The timeline is
laid out with the same talk timing the player plays (one UtteranceCache per character voice,
shared in the process), so blocks last exactly as long as the sound that plays. Edits go through `push`: the command is tried first with nobody listening, so an
edit that would leave a story that cannot be resolved is refused with a message and never
reaches the undo stack.
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QObject, Signal

from core.authoring.layout import Layout, layout
from core.commands import Command, CommandStack
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml import parse, resolve, save
from core.fml.checks import check

EMPTY_STORY = "<fml><model><param name=\"fps\" val=\"25\"/></model><story/></fml>"
_SHARED: dict[str, tuple] = {}     # character name -> (Character, UtteranceCache)


def shared_character(name: str = "demo"):
    """A bundled character and its speech cache, loaded once per process."""
    if name not in _SHARED:
        from core.character import load_character
        from core.render.speech_track import UtteranceCache
        character = load_character(name)
        _SHARED[name] = (character, UtteranceCache(character.voice()))
    return _SHARED[name]


class StorySession(QObject):
    changed = Signal()                 # the document was edited (any command, undo, redo)
    document_replaced = Signal()       # another story was opened
    events_changed = Signal()
    selection_changed = Signal(object)  # a Block, a Group or None
    time_changed = Signal(float)       # the playhead, ms
    player_created = Signal(object)    # the core Player, once
    message = Signal(str)              # an error or notice for the user

    def __init__(self, window=None, character=None, size: int = 512):
        super().__init__(window)
        self.window = window
        self.size = size
        self._character = character
        self._utterances = None
        self._player = None
        self.stack = CommandStack()    # used only without a main window (scripts, tests)
        self.doc: m.Document = parse(EMPTY_STORY)
        self.path: Path | None = None
        self.events: list[tuple[str, str, float]] = []
        self.time_ms = 0.0
        self.selection = None
        self.loop_range: tuple[float, float] | None = None
        self._layout: tuple[tuple, Layout] | None = None
        self._unsubscribe = self.doc.subscribe(self._doc_changed)

    # ---- the character and its player ------------------------------------------------------
    @property
    def character(self):
        if self._character is None:
            self._character, self._utterances = shared_character("demo")
        return self._character

    @property
    def utterances(self):
        if self._utterances is None:
            character = self.character
            if self._utterances is None:
                from core.render.speech_track import UtteranceCache
                self._utterances = UtteranceCache(character.voice())
        return self._utterances

    @property
    def timing(self):
        return self.utterances

    @property
    def has_player(self) -> bool:
        return self._player is not None

    @property
    def player(self):
        if self._player is None:
            from core.render.player import Player
            player = Player(self.character, size=self.size)
            player.utterances = self.utterances       # one speech cache with the timeline's
            player.load(self.doc)
            for name, value, at in self.events:
                player.set_event(name, value, at)
            self._player = player
            self.player_created.emit(player)
        return self._player

    def shutdown(self) -> None:
        if self._player is not None:
            self._player.close()

    # ---- the document ---------------------------------------------------------------------------
    def set_document(self, doc: m.Document, path: str | Path | None = None) -> None:
        self._unsubscribe()
        self.doc, self.path = doc, Path(path) if path else None
        self.events, self.selection, self.loop_range, self.time_ms = [], None, None, 0.0
        self._layout = None
        self._unsubscribe = doc.subscribe(self._doc_changed)
        if self._player is not None:
            self._player.load(doc)
        self.document_replaced.emit()
        self.changed.emit()

    def open(self, path: str | Path) -> None:
        from core.fml import load
        self.set_document(load(path), path)

    def save(self, path: str | Path | None = None) -> Path:
        target = Path(path) if path else self.path
        if target is None:
            raise ShowFaceError("the story has no file yet", hint="use Save story as…")
        save(self.doc, target)
        self.path = target
        return target

    def _doc_changed(self, _doc, _what: str) -> None:
        self._layout = None
        self.changed.emit()

    def layout(self) -> Layout:
        key = (id(self.doc), self.doc.revision, tuple(self.events))
        if self._layout is None or self._layout[0] != key:
            self._layout = (key, layout(self.doc, self.events, self.timing))
        return self._layout[1]

    def speech_track(self):
        """The story's speech as it plays (the waveform and visemes under the talk blocks)."""
        key = (id(self.doc), self.doc.revision, tuple(self.events))
        if getattr(self, "_track", (None,))[0] != key:
            from core.render.speech_track import SpeechTrack
            timeline = resolve(self.doc, events=self.events, timing=self.timing)
            self._track = (key, SpeechTrack(timeline, self.utterances, timeline.fps))
        return self._track[1]

    @property
    def fps(self) -> float:
        return self.layout().fps

    @property
    def duration_ms(self) -> float:
        """How long the story plays with the events set (up to where it waits)."""
        return self.layout().played_ms

    # ---- edits ------------------------------------------------------------------------------------
    def check(self, command: Command) -> None:
        """Raise ShowFaceError when doing `command` would leave a story that fails the parser's
        checks (so its XML would not read back) or cannot be resolved;
        the document is as before afterwards and no listener hears the trial."""
        listeners, self.doc._listeners = self.doc._listeners, []
        revision = self.doc.revision
        try:
            command.do()
            try:
                # the checks the parser makes too: what the studio writes always reads back
                problems = check(self.doc)
                if problems:
                    raise ShowFaceError(problems[0].message)   # (its line is the old text's)
                resolve(self.doc, events=self.events, timing=self.timing)
            finally:
                command.undo()
        finally:
            self.doc._listeners = listeners
            self.doc.revision = revision

    def push(self, command: Command | None) -> bool:
        """Apply `command` undoably; False (and a message) when it is refused."""
        if command is None:
            return False
        try:
            self.check(command)
        except ShowFaceError as exc:
            self.tell(str(exc))
            return False
        if self.window is not None:
            self.window.push(command)
        else:
            self.stack.push(command)
        return True

    def tell(self, text: str) -> None:
        self.message.emit(text)
        if self.window is not None:
            self.window.status(text.splitlines()[0])

    # ---- events, time, selection ---------------------------------------------------------------
    def set_event(self, name: str, value, at_ms: float | None = None) -> None:
        playing = self._player is not None and self._player.state == "playing"
        at = (self._player.position_ms if playing else self.time_ms) if at_ms is None else float(at_ms)
        if self._player is not None:
            self._player.set_event(name, value, at)
        else:
            resolve(self.doc, events=self.events + [(str(name), str(value), at)], timing=self.timing)
        self.events.append((str(name), str(value), at))
        self.events_changed.emit()

    def clear_events(self) -> None:
        self.events = []
        if self._player is not None:
            self._player.load(self.doc)
        self.events_changed.emit()

    def set_time(self, t_ms: float) -> None:
        self.time_ms = max(0.0, float(t_ms))
        self.time_changed.emit(self.time_ms)

    def select(self, item) -> None:
        self.selection = item
        self.selection_changed.emit(item)

    def event_choices(self) -> dict[str, list[str]]:
        """Each declared event and the values the story reacts to (excl branches, 0 for a loop)."""
        out: dict[str, list[str]] = {e.name: [] for e in self.doc.model.of(m.Event)}
        for node in self.doc.walk():
            if isinstance(node, m.Excl) and node.ev_name in out:
                for child in node.children:
                    if child.ev_val is not None and child.ev_val not in out[node.ev_name]:
                        out[node.ev_name].append(child.ev_val)
            repeat = getattr(node, "repeat", None)
            if repeat in out:
                for value in ("0", "1"):
                    if value not in out[repeat]:
                        out[repeat].append(value)
        return out

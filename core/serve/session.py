"""One page's player: the requests of core.serve.protocol carried out on a core Player, and
the Player's frames, sound and ends turned into messages.

`send(message)` must be safe to call from any thread (the server's puts it on its event loop);
the Player calls back on its playback thread. The session never plays sound on the server's
own speakers (sound=False): the page plays it.
"""
from __future__ import annotations

import re
import threading
from typing import Callable

from core.errors import Problem, ShowFaceError, ValidationError
from core.render.player import PLAYING, Player
from core.serve.protocol import Limits, Request, notice, pack_audio, pack_frame

_FRAME_TAGS = re.compile(r"<\s*/?\s*(fml|story|model)\b")


class Session:
    def __init__(self, character, send: Callable[[bytes | str], None], *, size: int = 256,
                 generator: str = "fix", limits: Limits | None = None):
        self.limits = limits or Limits()
        self.send = send
        self.player = Player(character, size=size, generator=generator, sound=False)
        self.player.on_frame(self._frame)
        self.player.on_audio(self._audio)
        self.player.on_end(self._end)
        self.doc = None
        self.fml_bytes = 0
        self._told_waiting: str | None = None
        self._reported_error = None
        self._lock = threading.Lock()        # one request at a time, whatever thread runs it

    # ---- requests ---------------------------------------------------------------------------
    def handle(self, req: Request) -> dict:
        """Carry out a checked request; ShowFaceError for what cannot be done."""
        with self._lock:
            return getattr(self, "_" + req.type)(req.body)

    def _load(self, body: dict) -> dict:
        from core.fml import parse
        name = body.get("name") or "<page>"
        text = body["fml"]
        # parsed as text here: the reader would take a string without '<' for a file name
        doc = parse(text, source=name)
        self._check_speech(doc, name)
        player = self.player
        was_playing, at = player.state == PLAYING, player.position_ms
        events = {str(k): str(v) for k, v in (body.get("events") or {}).items()}
        player.load(doc, events=events)
        self.doc, self.fml_bytes, self._told_waiting = doc, len(text.encode("utf-8")), None
        if body.get("keep_position"):
            player.seek(at)
            if was_playing:
                player.play()
        return self._info()

    def _append(self, body: dict) -> dict:
        """More acts at the end of the playing story, as DOM edits: events set so far stay."""
        from core.fml import dumps, parse
        from core.fml.edits import AddNode
        name = body.get("name") or "<append>"
        if self.doc is None:
            raise ShowFaceError("nothing to append to: load a story first")
        fragment = body["fml"]
        if _FRAME_TAGS.search(fragment):
            raise ShowFaceError("append takes <act> elements only, not <fml>, <story> or <model>",
                                file=name)
        # parsed inside the story so that its templates and events are known
        whole = dumps(self.doc).replace("<story/>", "<story></story>")
        cut = whole.rindex("</story>")
        prefix = whole[:cut] + "\n"
        if len((prefix + fragment + whole[cut:]).encode("utf-8")) > self.limits.max_fml_bytes:
            raise ShowFaceError(f"the story would be larger than {self.limits.max_fml_bytes} bytes",
                                file=name)
        try:
            doc = parse(prefix + fragment + "\n" + whole[cut:], source=name)
        except ValidationError as exc:
            raise _shifted(exc, prefix.count("\n"), fragment.count("\n") + 1, name) from None
        old = len(self.doc.story.children)
        acts = doc.story.children[old:]
        if not acts:
            raise ShowFaceError("append needs one or more <act> elements", file=name)
        self._check_speech(doc, name)
        for act in acts:
            AddNode(self.doc, self.doc.story, act).do()
        self.fml_bytes += len(fragment.encode("utf-8"))
        return self._info()

    def _check_speech(self, doc, name: str) -> None:
        # speaking is the dear part of a load (eSpeak runs before the first frame)
        from core.fml import model as m
        chars = sum(len(n.text or "") for n in doc.walk() if isinstance(n, m.Talk))
        if chars > self.limits.max_speech_chars:
            raise ShowFaceError(f"the story has {chars} characters to speak; this server speaks at "
                                f"most {self.limits.max_speech_chars} a story", file=name,
                                hint="send a shorter story")

    def _info(self) -> dict:
        p, prog = self.player, self.player.program
        return {"duration_ms": p.duration_ms, "fps": prog.splitter.fps,
                "frames": prog.frame_count, "width": p.generator.width,
                "height": p.generator.height, "sample_rate": prog.audio.sample_rate,
                "pending": p.pending, "events": sorted(self.doc.model.events),
                "fml_bytes": self.fml_bytes, "state": p.state}

    def _play(self, body: dict) -> dict:
        self.player.play()
        self._reported_error = None
        self._state()
        return {"state": self.player.state}

    def _pause(self, body: dict) -> dict:
        self.player.pause()
        self._state()
        return {"state": self.player.state, "position_ms": self.player.position_ms}

    def _stop(self, body: dict) -> dict:
        self.player.stop()
        self._told_waiting = None
        self._state()
        return {"state": self.player.state}

    def _seek(self, body: dict) -> dict:
        self.player.seek(float(body["ms"]))
        return {"position_ms": self.player.position_ms}

    def _event(self, body: dict) -> dict:
        name, value = body["name"], str(body["value"])
        self.player.set_event(name, value)
        if self._told_waiting == name:
            self._told_waiting = None
        return {"position_ms": self.player.position_ms, "pending": self.player.pending}

    def _edit(self, body: dict) -> dict:
        """One DOM edit of the playing document; the Player re-resolves it at the next frame."""
        from core.fml import model as m
        from core.fml.edits import SetAttribute, SetTalkText, find
        if self.doc is None:
            raise ShowFaceError("nothing to edit: load a story first")
        node = find(self.doc, body["path"])
        if "text" in body:
            if not isinstance(node, m.Talk):
                raise ShowFaceError(f"{body['path']} is a <{node.TAG}>; only a <talk> has text")
            SetTalkText(self.doc, node, body["text"]).do()
        else:
            value = body.get("value")
            SetAttribute(self.doc, node, body["attribute"], None if value is None else str(value)).do()
        return {"position_ms": self.player.position_ms, "duration_ms": self.player.duration_ms,
                "pending": self.player.pending}

    # ---- the Player's callbacks (playback thread) --------------------------------------------
    def _frame(self, frame) -> None:
        self.send(pack_frame(frame.index, frame.t_ms, frame.image, self.limits.jpeg_quality))
        pending = self.player.pending if frame.state.waiting else None
        if pending and self._told_waiting != pending["event"]:
            self._told_waiting = pending["event"]
            self.send(notice("waiting", event=pending["event"], at_ms=pending["at_ms"]))

    def _audio(self, index: int, block) -> None:
        self.send(pack_audio(index, index * 1000.0 / self.player.program.splitter.fps, block))

    def _end(self) -> None:
        self.send(notice("end", shown=self.player.shown, dropped=self.player.dropped))
        self.send(notice("state", state="stopped", position_ms=self.player.position_ms))

    def _state(self) -> None:
        self.send(notice("state", state=self.player.state, position_ms=self.player.position_ms))

    def check_player(self) -> None:
        """Report a failure on the playback thread (it has no callback for that) once."""
        err = self.player.error
        if err is not None and err is not self._reported_error:
            self._reported_error = err
            text = err.format() if isinstance(err, ShowFaceError) else \
                f"playback failed: {type(err).__name__}: {err}"
            self.send(notice("error", message=text))

    def close(self) -> None:
        self.player.close()


def _shifted(exc: ValidationError, offset: int, lines: int, name: str) -> ValidationError:
    """Problems in an appended fragment, at their lines in the fragment (past its end: its end)."""
    problems = []
    for p in exc.problems:
        line = p.line
        if line is not None:
            line = min(max(1, line - offset), lines)
        problems.append(Problem(p.message, name, line, p.col))
    return ValidationError(problems, file=name)

"""What goes over the page's WebSocket, both ways, and the limits on what a page may send.

Page -> server: JSON text messages `{"id": 7, "type": "load", ...}`; every one gets a reply
`{"type": "reply", "id": 7, "ok": true, "result": {...}}` or `{"ok": false, "error": "..."}`.

    load   {fml: str, events?: {name: value}, keep_position?: bool, name?: str}
    play | pause | stop    {}
    seek   {ms: number}
    event  {name: str, value: str | number}
    edit   {path: "/fml/story/act[2]/talk", attribute: str, value: str | null} or {path, text: str}
    append {fml: "<act>...</act>..."}   more acts at the end of the playing story (the video
                                        phone: the story goes on as the sender writes it)

Server -> page, unasked: `hello`, `state`, `waiting`, `end`, `error` (JSON), and one binary
message per video frame and per audio block (eq. 5.1: a block of one frame's sound):

    byte 0 kind (1 = JPEG frame, 2 = PCM s16le mono block), bytes 1-3 zero,
    uint32 frame index, float64 story time in ms, then the payload (little-endian throughout).

The page sends FML text only: it is parsed as text (never taken for a path), and nothing a
document names (<img src>, <sound src>) is ever opened; the server's one character is used.
"""
from __future__ import annotations

import json
import re
import struct
import time
from dataclasses import dataclass

import cv2
import numpy as np

from core.errors import ShowFaceError

KIND_FRAME, KIND_AUDIO = 1, 2
HEADER = struct.Struct("<B3xId")          # 16 bytes
REQUESTS = ("load", "append", "play", "pause", "stop", "seek", "event", "edit")
_NAME = re.compile(r"[A-Za-z0-9_.\-]{1,64}")


@dataclass(frozen=True)
class Limits:
    max_fml_bytes: int = 256 * 1024        # one story, UTF-8
    max_speech_chars: int = 20_000         # text to speak in one story (~20 minutes)
    rate: float = 20.0                     # request tokens refilled per second
    burst: float = 40.0                    # tokens a page may spend at once
    load_cost: float = 5.0                 # a load or an edit re-speaks the story: dearer
    max_sessions: int = 4                  # pages connected at once
    jpeg_quality: int = 80
    max_queued: int = 64                   # messages waiting for a slow page; then frames drop

    @property
    def max_message_bytes(self) -> int:
        # JSON escaping can double the text; bigger messages close the socket (1009)
        return 2 * self.max_fml_bytes + 64 * 1024


class RateLimit:
    """A token bucket: `allow(cost)` is False when the page asks faster than the limit."""

    def __init__(self, rate: float, burst: float, clock=time.monotonic):
        self.rate, self.burst, self.clock = rate, burst, clock
        self.tokens, self.t = burst, clock()

    def allow(self, cost: float = 1.0) -> bool:
        now = self.clock()
        self.tokens = min(self.burst, self.tokens + (now - self.t) * self.rate)
        self.t = now
        if self.tokens < cost:
            return False
        self.tokens -= cost
        return True


@dataclass
class Request:
    id: int | None
    type: str
    body: dict


def parse_request(text: str | bytes, limits: Limits) -> Request:
    """A page's message -> Request, or ShowFaceError saying what is wrong with it."""
    if isinstance(text, bytes):
        raise ShowFaceError("the server takes JSON text messages only, not binary ones")
    try:
        body = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ShowFaceError(f"message is not JSON: {exc.msg}", line=exc.lineno, col=exc.colno) from None
    if not isinstance(body, dict):
        raise ShowFaceError("a message is a JSON object with a \"type\"")
    rid = body.get("id")
    if rid is not None and (not isinstance(rid, int) or isinstance(rid, bool)):
        raise ShowFaceError("\"id\" must be an integer")
    kind = body.get("type")
    if kind not in REQUESTS:
        raise ShowFaceError(f"unknown request type {kind!r}", hint="one of " + ", ".join(REQUESTS))
    req = Request(rid, kind, body)
    _CHECKS.get(kind, lambda b, lim: None)(body, limits)
    return req


def _check_load(body: dict, limits: Limits) -> None:
    fml = body.get("fml")
    if not isinstance(fml, str):
        raise ShowFaceError("load needs \"fml\": the FML document as text")
    size = len(fml.encode("utf-8"))
    if size > limits.max_fml_bytes:
        raise ShowFaceError(f"the FML document is {size} bytes; this server takes at most "
                            f"{limits.max_fml_bytes}", hint="send a shorter story")
    events = body.get("events") or {}
    if not isinstance(events, dict) or len(events) > 64:
        raise ShowFaceError("\"events\" must be an object of at most 64 name: value pairs")
    for name, value in events.items():
        _check_event(name, value)
    label = body.get("name")
    if label is not None and (not isinstance(label, str) or not _NAME.fullmatch(label)):
        raise ShowFaceError("\"name\" labels the story in messages: letters, digits, . _ - only")


def _check_event(name, value) -> None:
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ShowFaceError(f"bad event name {name!r}")
    if isinstance(value, bool) or not isinstance(value, (str, int, float)) or len(str(value)) > 64:
        raise ShowFaceError(f"event {name!r}: the value must be a short string or a number")


def _check_seek(body: dict, limits: Limits) -> None:
    ms = body.get("ms")
    if isinstance(ms, bool) or not isinstance(ms, (int, float)) or not 0 <= ms <= 3.6e6:
        raise ShowFaceError("seek needs \"ms\": a story time between 0 and 3600000")


def _check_edit(body: dict, limits: Limits) -> None:
    path = body.get("path")
    if not isinstance(path, str) or len(path) > 512:
        raise ShowFaceError("edit needs \"path\", e.g. /fml/story/act[2]/talk")
    if "text" in body:
        if not isinstance(body["text"], str) or len(body["text"]) > 4096:
            raise ShowFaceError("edit \"text\" must be a string of at most 4096 characters")
        return
    attr, value = body.get("attribute"), body.get("value")
    if not isinstance(attr, str) or not _NAME.fullmatch(attr):
        raise ShowFaceError("edit needs \"attribute\" and \"value\" (null removes) or \"text\"")
    if value is not None and (not isinstance(value, (str, int, float)) or len(str(value)) > 256):
        raise ShowFaceError("edit \"value\" must be a short string or a number")


_CHECKS = {"load": _check_load, "append": _check_load, "seek": _check_seek, "edit": _check_edit,
           "event": lambda b, lim: _check_event(b.get("name"), b.get("value"))}


def reply(rid, result=None, error: str | None = None) -> str:
    if error is not None:
        return json.dumps({"type": "reply", "id": rid, "ok": False, "error": error})
    return json.dumps({"type": "reply", "id": rid, "ok": True, "result": result or {}})


def notice(kind: str, **fields) -> str:
    return json.dumps({"type": kind, **fields})


def pack_frame(index: int, t_ms: float, rgb: np.ndarray, quality: int = 80) -> bytes:
    ok, jpeg = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                            [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:  # pragma: no cover - OpenCV always encodes a uint8 RGB array
        raise RuntimeError("JPEG encoding failed")
    return HEADER.pack(KIND_FRAME, index, t_ms) + jpeg.tobytes()


def pack_audio(index: int, t_ms: float, block: np.ndarray) -> bytes:
    pcm = np.clip(np.asarray(block, dtype=np.float32), -1.0, 1.0)
    return HEADER.pack(KIND_AUDIO, index, t_ms) + (pcm * 32767.0).astype("<i2").tobytes()


def unpack(message: bytes) -> tuple[int, int, float, bytes]:
    """(kind, index, t_ms, payload) of a binary message: for tests and Python clients."""
    kind, index, t_ms = HEADER.unpack_from(message)
    return kind, index, t_ms, message[HEADER.size:]

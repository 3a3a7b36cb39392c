"""The default voice: eSpeak NG through ctypes, from the `espeakng-loader` wheel.

libespeak-ng is one global synthesizer per process (voice, rate and pitch are global state,
the synth callback is global), so every call into it holds `_LOCK`, and each `synthesize` sets
its own voice and parameters before speaking. Synchronous mode: `espeak_Synth` returns when
the callback has received all the audio and its events (phoneme events carry the mnemonic and
the audio position in ms; word events the character position of the word).
"""
from __future__ import annotations

import ctypes
import functools
import os
import re
import threading
from dataclasses import dataclass

import numpy as np

from core.errors import ShowFaceError
from core.speech.types import Phoneme, Utterance, Word

# espeak_AUDIO_OUTPUT, espeak_EVENT_TYPE, espeak_PARAMETER and flag values of speak_lib.h.
_AUDIO_OUTPUT_SYNCHRONOUS = 2
_INITIALIZE_PHONEME_EVENTS = 0x0001
_INITIALIZE_DONT_EXIT = 0x8000
_EVENT_LIST_TERMINATED, _EVENT_WORD, _EVENT_SENTENCE, _EVENT_PHONEME = 0, 1, 2, 7
_PARAM_RATE, _PARAM_VOLUME, _PARAM_PITCH = 1, 2, 3
_POS_CHARACTER = 1
_CHARS_UTF8 = 1
_ENDPAUSE = 0x1000

RATE_RANGE = (80, 450)    # words per minute eSpeak NG accepts
PITCH_RANGE = (0, 99)     # eSpeak's base pitch scale

_LOCK = threading.RLock()


class _EventId(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p), ("string", ctypes.c_char * 8)]


class _Event(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint),
                ("text_position", ctypes.c_int), ("length", ctypes.c_int),
                ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
                ("user_data", ctypes.c_void_p), ("id", _EventId)]


class _Voice(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("languages", ctypes.c_void_p),
                ("identifier", ctypes.c_char_p), ("gender", ctypes.c_ubyte),
                ("age", ctypes.c_ubyte), ("variant", ctypes.c_ubyte), ("xx1", ctypes.c_ubyte),
                ("score", ctypes.c_int), ("spare", ctypes.c_void_p)]


_SYNTH_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int,
                                   ctypes.POINTER(_Event))


@dataclass(frozen=True)
class VoiceInfo:
    """One voice eSpeak NG has: `name` selects it (`EspeakVoice(voice=name)`)."""

    name: str            # what espeak_SetVoiceByName takes, e.g. "en-us" (the file identifier's last part)
    title: str           # eSpeak's display name, e.g. "English_(America)"
    languages: tuple[str, ...]
    identifier: str      # file within espeak-ng-data/voices, e.g. "gmw/en-US"
    gender: str          # "male", "female" or ""


class _Engine:
    """The loaded library, initialized once; `_collect` is filled by the callback during a synth."""

    def __init__(self):
        try:
            import espeakng_loader  # noqa: PLC0415 - loaded on first use only
        except ImportError as exc:  # pragma: no cover - a dependency of the project
            raise ShowFaceError("eSpeak NG is not available: the espeakng-loader package is missing",
                                hint="pip install espeakng-loader") from exc
        self.data_path = espeakng_loader.get_data_path()
        lib = ctypes.CDLL(espeakng_loader.get_library_path())
        lib.espeak_Initialize.restype = ctypes.c_int
        lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
        lib.espeak_SetSynthCallback.argtypes = [_SYNTH_CALLBACK]
        lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
        lib.espeak_SetVoiceByName.restype = ctypes.c_int
        lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
        lib.espeak_SetParameter.restype = ctypes.c_int
        lib.espeak_Synth.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_uint, ctypes.c_int,
                                     ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_uint),
                                     ctypes.c_void_p]
        lib.espeak_Synth.restype = ctypes.c_int
        lib.espeak_Synchronize.restype = ctypes.c_int
        lib.espeak_ListVoices.argtypes = [ctypes.POINTER(_Voice)]
        lib.espeak_ListVoices.restype = ctypes.POINTER(ctypes.POINTER(_Voice))
        rate = lib.espeak_Initialize(_AUDIO_OUTPUT_SYNCHRONOUS, 200, self.data_path.encode(),
                                     _INITIALIZE_PHONEME_EVENTS | _INITIALIZE_DONT_EXIT)
        if rate <= 0:
            raise ShowFaceError(f"eSpeak NG failed to initialize with its data at {self.data_path}",
                                hint="reinstall espeakng-loader")
        self.lib = lib
        self.sample_rate = int(rate)
        self._chunks: list[np.ndarray] = []
        self._events: list[tuple[int, int, int, int, str]] = []
        self._callback = _SYNTH_CALLBACK(self._on_synth)   # kept alive as long as the engine
        lib.espeak_SetSynthCallback(self._callback)

    def _on_synth(self, wav, numsamples, events) -> int:
        if numsamples > 0 and wav:
            self._chunks.append(np.ctypeslib.as_array(wav, shape=(numsamples,)).copy())
        i = 0
        while events[i].type != _EVENT_LIST_TERMINATED:
            ev = events[i]
            label = ev.id.string.decode("ascii", "replace") if ev.type == _EVENT_PHONEME else ""
            # `sample` is the same position to the sample (audio_position is truncated to ms)
            ms = 1000.0 * ev.sample / self.sample_rate
            pos = ms if abs(ms - ev.audio_position) <= 2.0 else float(ev.audio_position)
            self._events.append((ev.type, pos, ev.text_position, ev.length, label))
            i += 1
        return 0

    def speak(self, text: str) -> tuple[np.ndarray, list[tuple[int, int, int, int, str]]]:
        """Int16 samples and raw events (type, audio position in ms, text position, length, label)."""
        self._chunks, self._events = [], []
        data = text.encode("utf-8") + b"\0"
        buf = ctypes.create_string_buffer(data, len(data))
        err = self.lib.espeak_Synth(buf, len(data), 0, _POS_CHARACTER, 0, _CHARS_UTF8 | _ENDPAUSE,
                                    None, None)
        if err != 0:
            raise ShowFaceError(f"eSpeak NG could not synthesize the text (error {err})")
        self.lib.espeak_Synchronize()
        audio = np.concatenate(self._chunks) if self._chunks else np.zeros(0, np.int16)
        return audio, self._events

    def voices(self) -> list[VoiceInfo]:
        table = self.lib.espeak_ListVoices(None)
        out, i = [], 0
        while table[i]:
            v = table[i].contents
            ident = v.identifier.decode("utf-8", "replace") if v.identifier else ""
            out.append(VoiceInfo(name=os.path.basename(ident).lower() if ident else "",
                                 title=(v.name or b"").decode("utf-8", "replace"),
                                 languages=tuple(_languages(v.languages)), identifier=ident,
                                 gender={1: "male", 2: "female"}.get(v.gender, "")))
            i += 1
        return out


def _languages(ptr: int | None) -> list[str]:
    """espeak_VOICE.languages: (priority byte, zero-terminated name) pairs, ended by a zero byte."""
    out = []
    if not ptr:
        return out
    pos = ptr
    while ctypes.c_ubyte.from_address(pos).value != 0:
        name = ctypes.string_at(pos + 1)
        out.append(name.decode("utf-8", "replace"))
        pos += 2 + len(name)
    return out


_ENGINE: list[_Engine] = []


def _engine() -> _Engine:
    """The one engine of the process, made on first use (under the lock: it is global state)."""
    with _LOCK:
        if not _ENGINE:
            _ENGINE.append(_Engine())
        return _ENGINE[0]


@functools.lru_cache(maxsize=1)
def _voice_table() -> tuple[VoiceInfo, ...]:
    with _LOCK:
        return tuple(sorted(_engine().voices(), key=lambda v: v.name))


def list_voices() -> list[VoiceInfo]:
    """Every voice (language) eSpeak NG has, sorted by name."""
    return list(_voice_table())


def list_variants() -> list[str]:
    """Voice variants ("f3", "m1", "klatt", …) that a voice name takes after a "+"."""
    with _LOCK:
        folder = os.path.join(_engine().data_path, "voices", "!v")
    return sorted(os.listdir(folder)) if os.path.isdir(folder) else []


def sample_rate() -> int:
    with _LOCK:
        return _engine().sample_rate


def resolve_voice(voice: str) -> str:
    """The name espeak_SetVoiceByName takes for `voice`: a voice name ("en-us"), a language eSpeak
    lists for a voice ("en-gb" is the voice "en"), or its title; "+variant" is kept ("+f3")."""
    base, plus, variant = voice.strip().partition("+")
    key = base.strip().lower()
    voices = list_voices()
    match = (next((v for v in voices if v.name == key), None)
             or next((v for v in voices if v.languages and v.languages[0].lower() == key), None)
             or next((v for v in voices if key in (x.lower() for x in v.languages)), None)
             or next((v for v in voices if v.title.lower() == key), None))
    if match is None:
        raise ShowFaceError(f"eSpeak NG has no voice {base!r}",
                            hint="`showface say --list-voices` lists them, e.g. en-us, en-gb, de, fr")
    if plus:
        variants = list_variants()
        if variant not in variants:
            common = ", ".join(v for v in variants if re.fullmatch(r"[fm]\d", v))
            raise ShowFaceError(f"eSpeak NG has no voice variant {variant!r}",
                                hint=f"variants include {common}, klatt, whisper")
        return f"{match.name}+{variant}"
    return match.name


class EspeakVoice:
    """eSpeak NG speaking `voice` ("en-us", "en-gb", "en-us+f3", …) at `rate` words per minute
    and base `pitch` 0–99. `synthesize(text)` gives float32 audio at eSpeak's rate (22050 Hz)
    with every phoneme and word timed on it."""

    def __init__(self, voice: str = "en-us", rate: int = 175, pitch: int = 50):
        voice = voice.strip()
        self._espeak_name = resolve_voice(voice)
        if not RATE_RANGE[0] <= int(rate) <= RATE_RANGE[1]:
            raise ShowFaceError(f"speech rate {rate} is outside {RATE_RANGE[0]}–{RATE_RANGE[1]} "
                                "words per minute")
        if not PITCH_RANGE[0] <= int(pitch) <= PITCH_RANGE[1]:
            raise ShowFaceError(f"pitch {pitch} is outside {PITCH_RANGE[0]}–{PITCH_RANGE[1]}")
        self.voice, self.rate, self.pitch = voice, int(rate), int(pitch)

    @property
    def name(self) -> str:
        return f"espeak:{self.voice}"

    @property
    def sample_rate(self) -> int:
        return sample_rate()

    def __repr__(self) -> str:
        return f"EspeakVoice(voice={self.voice!r}, rate={self.rate}, pitch={self.pitch})"

    def synthesize(self, text: str) -> Utterance:
        text = " ".join(text.split())
        with _LOCK:
            eng = _engine()
            if eng.lib.espeak_SetVoiceByName(self._espeak_name.encode("utf-8")) != 0:
                raise ShowFaceError(f"eSpeak NG could not select voice {self.voice!r}")
            eng.lib.espeak_SetParameter(_PARAM_RATE, self.rate, 0)
            eng.lib.espeak_SetParameter(_PARAM_PITCH, self.pitch, 0)
            eng.lib.espeak_SetParameter(_PARAM_VOLUME, 100, 0)
            samples, events = eng.speak(text) if text else (np.zeros(0, np.int16), [])
            sr = eng.sample_rate
        audio = samples.astype(np.float32) / 32768.0
        duration_ms = 1000.0 * len(audio) / sr
        return Utterance(audio=audio, sample_rate=sr,
                         phonemes=_phonemes(events, duration_ms),
                         words=_words(events, text, duration_ms))


def _phonemes(events, duration_ms: float) -> list[Phoneme]:
    """Phoneme events to phonemes; each ends where the next starts (the last at the audio end)."""
    raw = []
    for kind, pos, _tp, _ln, label in events:
        if kind != _EVENT_PHONEME or not label:
            continue
        if label.startswith("(") and label.endswith(")"):   # "(en)": a switch of language, no sound
            continue
        stressed = any(c in label for c in "'")
        symbol = label.replace("'", "").replace(",", "")
        if symbol:
            raw.append((symbol, float(min(pos, duration_ms)), stressed))
    if raw and raw[0][1] > 0:   # the lead-in silence before the first event is a pause too
        raw.insert(0, ("_", 0.0, False))
    out = []
    for i, (symbol, start, stressed) in enumerate(raw):
        end = raw[i + 1][1] if i + 1 < len(raw) else duration_ms
        if end > start:   # eSpeak sometimes emits a zero-length marker phoneme; drop it
            out.append(Phoneme(symbol, start, end, stressed))
    return out


def _words(events, text: str, duration_ms: float) -> list[Word]:
    """Word events to words; a word ends at the next word's start, less any pause between.

    eSpeak speaks some word pairs as one ("in the") and sends one event for them; the word's
    text runs to the next event's word, so the words always cover the whole text."""
    starts = [(float(pos), tp) for kind, pos, tp, _ln, _ in events if kind == _EVENT_WORD]
    pauses = [float(pos) for kind, pos, _tp, _ln, label in events
              if kind == _EVENT_PHONEME and label.startswith("_")]
    out = []
    for i, (start, tp) in enumerate(starts):
        nxt = starts[i + 1] if i + 1 < len(starts) else (duration_ms, len(text) + 1)
        end = min([p for p in pauses if start < p < nxt[0]], default=nxt[0])
        word = text[max(tp - 1, 0):max(nxt[1] - 1, 0)].strip().rstrip(_PUNCTUATION).strip()
        out.append(Word(word, start, max(end, start)))
    return out


_PUNCTUATION = " .,;:!?\"')]}-\u2026"

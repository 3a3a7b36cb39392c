"""Voices by name: what a character's `voice`, FML's `<sound src>` and `showface say --voice` take.

A voice spec is one of
* "espeak" (eSpeak NG, American English), "espeak:en-gb", "espeak:en-us+f3", "espeak:de" …;
* a bare eSpeak voice or language name ("en-gb", "fr", "en-us+m3");
* a personalized diphone voice: a folder made by `showface voice build` (or "diphone:FOLDER").
Relative folders are taken from `base` (e.g. the character's folder) when given.
"""
from __future__ import annotations

from pathlib import Path
from typing import Protocol, runtime_checkable

from core.errors import ShowFaceError
from core.speech.types import Utterance

DEFAULT_ESPEAK = "en-us"


@runtime_checkable
class Voice(Protocol):
    """Anything that speaks: text in, audio with timed phonemes and words out."""

    @property
    def name(self) -> str: ...

    def synthesize(self, text: str) -> Utterance: ...


def _looks_like_path(spec: str) -> bool:
    return "/" in spec or "\\" in spec or spec.startswith(".") or spec.startswith("~")


def load_voice(spec: str | None = None, *, rate: int | None = None, pitch: int | None = None,
               base: str | Path | None = None) -> Voice:
    """The voice `spec` names (see the module docstring); None or "" is eSpeak's en-us.
    `rate` (words a minute) and `pitch` (0–99) apply to eSpeak voices only."""
    from core.speech.espeak import EspeakVoice  # noqa: PLC0415 - loads libespeak-ng on first use

    spec = (spec or "espeak").strip()
    kw = {k: v for k, v in (("rate", rate), ("pitch", pitch)) if v is not None}
    if spec == "espeak" or spec.startswith("espeak:"):
        return EspeakVoice(spec.partition(":")[2].strip() or DEFAULT_ESPEAK, **kw)
    diphone = spec.startswith("diphone:")
    path_text = spec.partition(":")[2] if diphone else spec
    path = Path(path_text).expanduser()
    if base is not None and not path.is_absolute():
        path = Path(base) / path
    if diphone or path.is_dir() or _looks_like_path(spec):
        if not path.is_dir():
            raise ShowFaceError(f"no diphone voice folder {path}",
                                hint="build one with `showface voice build DIR -o VOICE`, or use "
                                     "an eSpeak voice such as espeak:en-us")
        if kw:
            raise ShowFaceError("--rate and --pitch apply to eSpeak voices only",
                                file=path, hint="a diphone voice speaks at its speaker's own rate")
        return _load_diphone(path)
    return EspeakVoice(spec, **kw)


def _load_diphone(path: Path) -> Voice:
    try:
        from core.speech.diphone.voice import DiphoneVoice  # noqa: PLC0415 - optional, heavy
    except ImportError as exc:
        raise ShowFaceError("diphone voices are not available in this installation",
                            file=path) from exc
    try:
        return DiphoneVoice.load(path)
    except ShowFaceError:
        raise
    except (OSError, ValueError, KeyError) as exc:
        raise ShowFaceError(f"not a diphone voice: {exc}", file=path,
                            hint="build one with `showface voice build DIR -o VOICE`") from exc


def espeak_voice_names() -> list[str]:
    """The names `load_voice` takes for eSpeak (one per voice eSpeak NG has)."""
    from core.speech.espeak import list_voices  # noqa: PLC0415
    return [v.name for v in list_voices()]

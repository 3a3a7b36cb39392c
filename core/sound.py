"""Sound output through sounddevice, imported lazily: sounddevice needs the PortAudio system
library, which a fresh machine may lack. Importing core never fails for that; playback asks
`sound_available()` and plays on silently, saying why, when there is no sound."""
from __future__ import annotations

import functools
import sys


@functools.lru_cache(maxsize=1)
def _probe():
    try:
        import sounddevice  # noqa: PLC0415 - lazy on purpose
    except OSError as exc:  # PortAudio library not found
        return None, (f"no sound: the PortAudio library is missing ({exc}); "
                      "install it (Debian/Ubuntu: apt-get install libportaudio2) to hear playback")
    except Exception as exc:  # pragma: no cover - any other import failure
        return None, f"no sound: sounddevice failed to load ({exc})"
    if not _plays(sounddevice):
        return None, "no sound: no output device (PortAudio lists none that plays)"
    return sounddevice, None


def _plays(sd) -> bool:
    try:
        sd.query_devices(kind="output")
        return True
    except Exception:
        return fallback_output(sd) is not None


def fallback_output(sd):
    """The device to play on when PortAudio has no default output (a JACK server alone
    leaves it without one): the first device that plays. None where the default works (or
    `sd` cannot tell: a stand-in for tests)."""
    try:
        sd.query_devices(kind="output")
        return None
    except Exception:
        pass
    try:
        devices = sd.query_devices()
    except Exception:
        return None
    return next((d["index"] for d in devices if d["max_output_channels"] > 0), None)


def sound_available() -> tuple[bool, str | None]:
    """(True, None) when sound can play, else (False, a sentence saying why)."""
    module, why = _probe()
    return module is not None, why


def sounddevice_module():
    """The sounddevice module, or None when sound is unavailable (see sound_available)."""
    return _probe()[0]


def refresh_sound() -> tuple[bool, str | None]:
    """Look for sound devices again (PortAudio lists them once, when it starts): after a
    sound server started or the ALSA configuration changed. No stream may be open."""
    module = sys.modules.get("sounddevice")  # loaded even when it found no device
    if module is not None:
        module._terminate()   # sounddevice's own pair: Pa_Terminate, then Pa_Initialize
        module._initialize()
    _probe.cache_clear()
    return sound_available()

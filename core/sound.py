"""Sound output through sounddevice, imported lazily: sounddevice needs the PortAudio system
library, which a fresh machine may lack. Importing core never fails for that; playback asks
`sound_available()` and plays on silently, saying why, when there is no sound."""
from __future__ import annotations

import functools


@functools.lru_cache(maxsize=1)
def _probe():
    try:
        import sounddevice  # noqa: PLC0415 - lazy on purpose
    except OSError as exc:  # PortAudio library not found
        return None, (f"no sound: the PortAudio library is missing ({exc}); "
                      "install it (Debian/Ubuntu: apt-get install libportaudio2) to hear playback")
    except Exception as exc:  # pragma: no cover - any other import failure
        return None, f"no sound: sounddevice failed to load ({exc})"
    try:
        sounddevice.query_devices(kind="output")
    except Exception as exc:
        return None, f"no sound: no output device ({exc})"
    return sounddevice, None


def sound_available() -> tuple[bool, str | None]:
    """(True, None) when sound can play, else (False, a sentence saying why)."""
    module, why = _probe()
    return module is not None, why


def sounddevice_module():
    """The sounddevice module, or None when sound is unavailable (see sound_available)."""
    return _probe()[0]

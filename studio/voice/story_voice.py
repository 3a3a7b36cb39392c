"""Make the open story speak with a character's new voice.

The story session (studio.timeline.session) keeps one UtteranceCache per character, shared by
the timeline's talk timing, the preview's Player and the export; it is made once and never
looks at character.json again. After a voice change this swaps the voice inside that same cache
(so every holder of it hears the new voice), empties it, and has the layout and the Player
rebuilt. An adapter over the session's internals, kept here so the timeline area need not know
about voices; a session API (`session.set_voice(spec)`) would replace it.
"""
from __future__ import annotations

from pathlib import Path


def _same(a: Path, b: Path) -> bool:
    try:
        return Path(a).resolve() == Path(b).resolve()
    except OSError:
        return False


def _revoice(character, cache) -> None:
    from core.character import load_character
    character.voice_spec = load_character(character.folder).voice_spec
    character._voice = None                 # Character.voice() loads it again on first use
    voice = character.voice()
    with cache._lock:
        cache.voice = voice
        cache._cache.clear()


def refresh_story_voice(session, folder: str | Path) -> bool:
    """Reload the voice of the character in `folder` wherever the story uses it; True when the
    open story speaks with that character (its timeline and player were refreshed)."""
    from studio.timeline import session as session_module
    folder = Path(folder)
    done = set()
    for character, cache in list(session_module._SHARED.values()):
        if _same(character.folder, folder):
            _revoice(character, cache)
            done.add(id(cache))
    character = session._character
    if character is None or not _same(character.folder, folder):
        return False
    cache = session.utterances
    if id(cache) not in done:
        _revoice(character, cache)
    session._layout = None
    session.__dict__.pop("_track", None)
    if session.has_player:
        session.player.utterances = cache
        session.player.load(session.doc)
    session.changed.emit()
    return True


def use_character(session, character) -> None:
    """Have the open story played by `character` (a core Character) with its own voice: the
    timeline's talk timing, the preview and the export all take its speech cache."""
    from core.render.speech_track import UtteranceCache
    if session.has_player:
        session.player.close()
        session._player = None             # the next use makes a Player for this character
    session._character = character
    session._utterances = UtteranceCache(character.voice())
    session._layout = None
    session.__dict__.pop("_track", None)
    session.changed.emit()

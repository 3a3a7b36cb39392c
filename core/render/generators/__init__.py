"""Video kernels ("generators"): a face state -> one frame. Chosen by name.

A generator is a class `Gen(character, size)` with the `Generator` protocol of
core.render.protocols. Plug-ins register under the entry-point group `showface.generators`
(pyproject.toml); the built-in ones are also found without installed metadata.
"""
from __future__ import annotations

from importlib import import_module, metadata

from core.errors import ShowFaceError

GROUP = "showface.generators"
BUILTIN = {"fix": "core.render.generators.fix:FixGenerator",
           "morph": "core.render.generators.morph:MorphGenerator"}


def _load(target: str):
    module, _, attr = target.partition(":")
    return getattr(import_module(module), attr)


def available() -> dict[str, str]:
    """name -> "module:Class" of every generator, entry points over the built-in ones."""
    found = dict(BUILTIN)
    try:
        for ep in metadata.entry_points(group=GROUP):
            found[ep.name] = ep.value
    except Exception:  # broken metadata must not hide the built-in generators
        pass
    return found


def generator_class(name: str):
    gens = available()
    if name not in gens:
        raise ShowFaceError(f"unknown generator {name!r}", hint="known: " + ", ".join(sorted(gens)))
    try:
        return _load(gens[name])
    except (ImportError, AttributeError) as exc:
        raise ShowFaceError(f"generator {name!r} cannot be loaded from {gens[name]}: {exc}") from None


def make_generator(name: str, character, size: int):
    return generator_class(name)(character, size)

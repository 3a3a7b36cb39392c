"""Phoneme classes of eSpeak's English mnemonics, and the fallback rule for missing diphones.

The rule (stated once, used by the voice): a diphone a-b that the bank lacks is replaced by the
bank's diphone x-y with the smallest `phoneme_distance(a, x) + phoneme_distance(b, y)`, where
  0  same phoneme
  1  same manner, voicing and place (t / t#, a vowel and its length variant)
  2  same manner and voicing, or same manner and place
  3  same manner (stop, fricative, nasal, ... or vowel of another position)
  4  same major group (vowel / sonorant consonant / obstruent)
  6  different groups
and a pause only ever stands for a pause, so a spoken phoneme never becomes silence.
"""
from __future__ import annotations

import functools
import math

PAUSE = "_"

# consonants: (manner, voiced, place)
_CONSONANTS = {
    "p": ("stop", False, "labial"), "b": ("stop", True, "labial"),
    "t": ("stop", False, "alveolar"), "t#": ("stop", False, "alveolar"),
    "d": ("stop", True, "alveolar"), "*": ("stop", True, "alveolar"),
    "k": ("stop", False, "velar"), "g": ("stop", True, "velar"), "?": ("stop", False, "glottal"),
    "tS": ("affricate", False, "postalveolar"), "dZ": ("affricate", True, "postalveolar"),
    "f": ("fricative", False, "labial"), "v": ("fricative", True, "labial"),
    "T": ("fricative", False, "dental"), "D": ("fricative", True, "dental"),
    "s": ("fricative", False, "alveolar"), "z": ("fricative", True, "alveolar"),
    "S": ("fricative", False, "postalveolar"), "Z": ("fricative", True, "postalveolar"),
    "h": ("fricative", False, "glottal"), "x": ("fricative", False, "velar"),
    "C": ("fricative", False, "palatal"),
    "m": ("nasal", True, "labial"), "n": ("nasal", True, "alveolar"), "N": ("nasal", True, "velar"),
    "n-": ("nasal", True, "alveolar"), "m-": ("nasal", True, "labial"),
    "l": ("liquid", True, "alveolar"), "l-": ("liquid", True, "alveolar"),
    "r": ("liquid", True, "postalveolar"), "r-": ("liquid", True, "postalveolar"),
    "R": ("liquid", True, "postalveolar"),
    "w": ("glide", True, "labial"), "W": ("glide", False, "labial"), "j": ("glide", True, "palatal"),
}
_SONORANT = {"nasal", "liquid", "glide"}

# vowels: (position, kind) — kind "mono" or "diph"; position front/central/back
_VOWELS = {
    "i": ("front", "mono"), "i:": ("front", "mono"), "I": ("front", "mono"), "I2": ("front", "mono"),
    "e": ("front", "mono"), "E": ("front", "mono"), "a": ("front", "mono"), "a#": ("front", "mono"),
    "eI": ("front", "diph"), "i@": ("front", "diph"), "e@": ("front", "diph"), "i@3": ("front", "diph"),
    "@": ("central", "mono"), "@2": ("central", "mono"), "@5": ("central", "mono"),
    "I#": ("central", "mono"), "3": ("central", "mono"), "3:": ("central", "mono"),
    "V": ("central", "mono"), "@L": ("central", "mono"),
    "A:": ("back", "mono"), "A": ("back", "mono"), "0": ("back", "mono"), "O": ("back", "mono"),
    "O:": ("back", "mono"), "U": ("back", "mono"), "u:": ("back", "mono"), "u": ("back", "mono"),
    "aI": ("front", "diph"), "aU": ("back", "diph"), "OI": ("back", "diph"), "oU": ("back", "diph"),
    "A@": ("back", "diph"), "O@": ("back", "diph"), "o@": ("back", "diph"), "U@": ("back", "diph"),
    "aI@": ("front", "diph"), "aU@": ("back", "diph"), "aI3": ("front", "diph"),
}


def normalize(symbol: str) -> str:
    """eSpeak mnemonic without stress marks; every pause ("_", "_:", "_!") becomes "_"."""
    s = symbol.replace("'", "").replace(",", "").strip()
    return PAUSE if s.startswith("_") or not s else s


def describe(symbol: str) -> tuple[str, str, object, object]:
    """(group, manner, voicing, place) of a phoneme; unknown symbols are guessed by their look."""
    s = normalize(symbol)
    if s == PAUSE:
        return ("pause", "pause", None, None)
    if s in _CONSONANTS:
        manner, voiced, place = _CONSONANTS[s]
        return ("sonorant" if manner in _SONORANT else "obstruent", manner, voiced, place)
    if s in _VOWELS:
        position, kind = _VOWELS[s]
        return ("vowel", "vowel-" + kind, True, position)
    if s[0] in "aAeEiIoOuUV@03":   # an unlisted vowel variant
        return ("vowel", "vowel-mono", True, "central")
    return ("obstruent", "other", None, None)


@functools.lru_cache(maxsize=4096)
def phoneme_distance(a: str, b: str) -> float:
    """How far phoneme b is from standing in for phoneme a (the scale in the module docstring)."""
    a, b = normalize(a), normalize(b)
    if a == b:
        return 0.0
    ga, ma, va, pa = describe(a)
    gb, mb, vb, pb = describe(b)
    if (ga == "pause") != (gb == "pause"):
        return math.inf
    if ma == mb:
        if va == vb and pa == pb:
            return 1.0
        return 2.0 if (va == vb or pa == pb) else 3.0
    if ga == "vowel" and gb == "vowel":  # a monophthong for a diphthong or back
        return 2.0 if pa == pb else 3.0
    return 4.0 if ga == gb else 6.0


def is_pause(symbol: str) -> bool:
    return normalize(symbol) == PAUSE

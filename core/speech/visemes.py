"""Phoneme → viseme tables, all in one place.

Two viseme sets are used:

* The thesis's 11 (Table 4-1), the mouth images a ShowFace character is animated with:

  ====  ==============  ====  ==============
  A     s*o*ft          m     *m*other
  a     *a*pple         n     *n*o
  E     s*ee*           o     *go*
  e     s*e*t           u     f*oo*t
  i     s*i*t           v     *v*ideo
  NULL  (silence)
  ====  ==============  ====  ==============

* MPEG-4's 14 + none (FAP 1 ``viseme_select``, ISO/IEC 14496-2), written to ``.fap`` files:
  0 none · 1 p b m · 2 f v · 3 T D · 4 t d · 5 k g · 6 tS dZ S · 7 s z · 8 n l · 9 r ·
  10 A: (car) · 11 e (bed) · 12 I (tip) · 13 Q (top) · 14 U (book).

``PHONEME_VISEMES`` maps every phoneme mnemonic of eSpeak NG's English phoneme tables (en, en-us,
en-rp, en-sc, en-n, en-wi, en-wm and the base tables they include) to one of each, chosen per
phoneme (not composed through the other set, which would lose detail). The thesis has only
three consonant shapes, so every other consonant takes the nearest: teeth-together, lips apart
``n`` for the tongue and throat consonants; ``u`` for the rounded w; ``E`` for the spread j.
``h`` and the glottal stop have no shape of their own: they take a neutral half-open ``e``.
Other languages' phonemes go through `visemes_for`, which falls back by a stated rule.
"""
from __future__ import annotations

THESIS_VISEMES: tuple[str, ...] = ("A", "a", "E", "e", "i", "m", "n", "o", "u", "v", "NULL")
THESIS_EXAMPLES: dict[str, str] = {"A": "soft", "a": "apple", "E": "see", "e": "set", "i": "sit",
                                   "m": "mother", "n": "no", "o": "go", "u": "foot",
                                   "v": "video", "NULL": "(silence)"}

MPEG4_VISEMES: dict[int, str] = {0: "none", 1: "p b m", 2: "f v", 3: "T D", 4: "t d", 5: "k g",
                                 6: "tS dZ S", 7: "s z", 8: "n l", 9: "r", 10: "A:", 11: "e",
                                 12: "I", 13: "Q", 14: "U"}

# The nearest MPEG-4 viseme of each thesis viseme, and back (FAP 1 export and .fap import).
THESIS_TO_MPEG4: dict[str, int] = {"A": 13, "a": 10, "E": 12, "e": 11, "i": 12, "m": 1, "n": 8,
                                   "o": 13, "u": 14, "v": 2, "NULL": 0}
MPEG4_TO_THESIS: dict[int, str] = {0: "NULL", 1: "m", 2: "v", 3: "n", 4: "n", 5: "n", 6: "n",
                                   7: "n", 8: "n", 9: "n", 10: "A", 11: "e", 12: "i", 13: "A",
                                   14: "u"}


def _rows(spec: str) -> dict[str, tuple[str, int]]:
    """'thesis mpeg4: ph ph ph' lines to {phoneme: (thesis, mpeg4)}."""
    out: dict[str, tuple[str, int]] = {}
    for line in spec.strip().splitlines():
        head, phonemes = line.split(":", 1) if not line.startswith("NULL") else line.split(" | ")
        thesis, mpeg4 = head.split()
        for ph in phonemes.split():
            assert ph not in out, ph
            out[ph] = (thesis, int(mpeg4))
    return out


# thesis viseme, MPEG-4 viseme: the eSpeak mnemonics (stress marks removed) that take them.
PHONEME_VISEMES: dict[str, tuple[str, int]] = _rows("""
NULL 0 | _ _: _:: _! _| _;_ _^_ _X1 ||
m 1: p b m m- p- ph B
v 2: f v v#
n 3: T D
n 4: t d t# t2 t- d# t[ d[ ts dz
n 5: k g N N- k# k- kh c c2 q x X
n 6: tS dZ S Z tS; dZ; S; Z; J J^ C Q Q^ Q" s; z;
n 7: s z s2 z# z/2 s. z.
n 8: n l l- n- n. n^ l/ l/2 l/3 l^ l. l# L L/ @L ;
n 9: r r- r/ r. R R2 R3 r" ** *
A 10: A: A@ A# A~ aa V VR
a 10: a a# a#2 a/ a2 aI aI2 aI3 aI@ aU aU@
e 11: e E E# E2 e: e# e@ eI eU @ @# @- @2 @5 3 3:
E 12: i i: i@ i@3 IR j
i 12: I I# I2 I2#
A 13: 0 0# 02 O O: O2 O@ O~ o@
o 13: o o: oU oU# OI oI
u 14: U U@ u u: uI w w#
e 5: h ?
""")


def strip_stress(symbol: str) -> str:
    """An eSpeak phoneme event's mnemonic without its stress marks (' primary, , secondary)."""
    return symbol.replace("'", "").replace(",", "")


def is_pause(symbol: str) -> bool:
    return strip_stress(symbol).startswith("_") or symbol == "||"


def visemes_for(symbol: str, strict: bool = False) -> tuple[str, int]:
    """(thesis viseme, MPEG-4 viseme) of an eSpeak phoneme mnemonic.

    English phonemes are all in PHONEME_VISEMES. For another language's phoneme (`strict=False`)
    the rule is: the same mnemonic without its modifiers (#, digits, ~, ^, ., ;, /, -, ") if that
    is in the table, else its first letter, else a neutral half-open mouth (e, 11). With
    `strict=True` an unknown mnemonic raises KeyError instead."""
    sym = strip_stress(symbol)
    if sym in PHONEME_VISEMES:
        return PHONEME_VISEMES[sym]
    if strict:
        raise KeyError(symbol)
    if sym.startswith("_"):
        return PHONEME_VISEMES["_"]
    bare = sym.rstrip("#0123456789~^.;/-\"'")
    if bare in PHONEME_VISEMES:
        return PHONEME_VISEMES[bare]
    for ch in (sym[:1], sym[:1].lower()):
        if ch in PHONEME_VISEMES:
            return PHONEME_VISEMES[ch]
    return ("e", 11)


def thesis_viseme(symbol: str) -> str:
    return visemes_for(symbol)[0]


def mpeg4_viseme(symbol: str) -> int:
    return visemes_for(symbol)[1]

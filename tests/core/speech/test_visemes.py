"""Phoneme → viseme tables: every English phoneme eSpeak NG has or emits maps to both sets."""
from __future__ import annotations

import os
import struct
from collections import Counter

import pytest

from core.speech.espeak import EspeakVoice
from core.speech.visemes import (MPEG4_TO_THESIS, MPEG4_VISEMES, PHONEME_VISEMES, THESIS_TO_MPEG4,
                                 THESIS_VISEMES, visemes_for)


def _english_phoneme_tables() -> set[str]:
    """Mnemonics of eSpeak's English phoneme tables and the base table they include, read from
    its compiled phontab (stress marks, virtual and control entries left out)."""
    import espeakng_loader
    data = open(os.path.join(espeakng_loader.get_data_path(), "phontab"), "rb").read()
    (n_tables,), pos, tables = struct.unpack_from("<i", data, 0), 4, []
    for _ in range(n_tables):
        n_ph, include = data[pos], data[pos + 1]
        name = data[pos + 4:pos + 36].split(b"\0")[0].decode()
        pos += 36
        phs = []
        for _ in range(n_ph):
            mnemonic, _flags, _prog, _code, kind = struct.unpack_from("<IIHBB", data, pos)
            pos += 16
            phs.append((struct.pack("<I", mnemonic).rstrip(b"\0").decode("latin1"), kind))
        tables.append((name, include, phs))
    out = set()
    for i, (name, _inc, _phs) in enumerate(tables):
        if not name.startswith("en"):
            continue
        j = i
        while j > 0:   # table 0 is the control table; `include` counts from 1
            out |= {p for p, kind in tables[j][2] if p and kind not in (1, 9) and p[0] != "#"}
            j = tables[j][1] - 1
    return out


def test_tables_are_complete_and_consistent():
    assert len(THESIS_VISEMES) == 11 and set(MPEG4_VISEMES) == set(range(15))
    assert set(THESIS_TO_MPEG4) == set(THESIS_VISEMES)
    assert set(MPEG4_TO_THESIS) == set(MPEG4_VISEMES)
    for thesis, mpeg4 in PHONEME_VISEMES.values():
        assert thesis in THESIS_VISEMES and mpeg4 in MPEG4_VISEMES
    # every viseme of both sets is reached by some phoneme
    assert {t for t, _ in PHONEME_VISEMES.values()} == set(THESIS_VISEMES)
    assert {m for _, m in PHONEME_VISEMES.values()} == set(MPEG4_VISEMES)
    # the two sets agree: silence is silence, lips are lips
    for thesis, mpeg4 in PHONEME_VISEMES.values():
        assert (thesis == "NULL") == (mpeg4 == 0)
        assert (thesis == "m") == (mpeg4 == 1)
        assert (thesis == "v") == (mpeg4 == 2)


def test_every_phoneme_in_espeaks_english_tables_maps():
    table = _english_phoneme_tables()
    assert len(table) > 100
    missing = sorted(table - set(PHONEME_VISEMES))
    assert not missing, f"eSpeak English phonemes without a viseme: {missing}"


def test_textbook_examples():
    assert visemes_for("p") == ("m", 1) and visemes_for("m") == ("m", 1)
    assert visemes_for("f") == ("v", 2) and visemes_for("v") == ("v", 2)
    assert visemes_for("'i:") == ("E", 12)       # see; stress marks ignored
    assert visemes_for("I") == ("i", 12)         # sit
    assert visemes_for("E") == ("e", 11)         # set (British)
    assert visemes_for("a") == ("a", 10)         # apple
    assert visemes_for("oU") == ("o", 13)        # go
    assert visemes_for("U") == ("u", 14)         # foot
    assert visemes_for("0") == ("A", 13)         # soft (British)
    assert visemes_for("n") == ("n", 8) and visemes_for("T")[1] == 3 and visemes_for("S")[1] == 6
    assert visemes_for("_:") == ("NULL", 0)


def test_unknown_phonemes_fall_back_by_the_rule():
    with pytest.raises(KeyError):
        visemes_for("y:", strict=True)
    assert visemes_for("t#3") == visemes_for("t")     # modifiers stripped
    assert visemes_for("y:") == ("e", 11)             # nothing like it: neutral
    assert visemes_for("_^_x") == ("NULL", 0)


@pytest.mark.parametrize("voice", ["en-us", "en-gb", "en-gb-scotland"])
def test_every_phoneme_espeak_emits_for_a_large_english_text_maps(shared, voice):
    text = (shared.parent / "seed" / "showface-thesis.txt").read_text(encoding="utf-8")
    paragraphs = [p for p in text.split("\n\n") if len(p) > 200][:25]
    extra = ("Loch Ness, the Bach fugue, genre, beige, azure, jamais vu, naïve, Worcestershire, "
             "uh-oh! 1,234.5 km, Dr. Smith's 3rd AI/ML e-mail at 10:45 p.m. — hmm, huh?")
    seen: Counter[str] = Counter()
    v = EspeakVoice(voice)
    for p in paragraphs + [extra]:
        seen.update(ph.symbol for ph in v.synthesize(p).phonemes)
    assert sum(seen.values()) > 5000 and len(seen) > 50
    missing = {s: c for s, c in seen.items() if s not in PHONEME_VISEMES}
    assert not missing, f"{voice} emitted phonemes without a viseme: {missing}"

"""The demo character's FTF library (assets/demo/ftf), learned from real model photos where
../shared/data shows a state, derived from MPEG-4 FAP semantics where none does.

* Visemes: GRID speaker s1, each at its articulatory peak (core.character.grid_visemes), so a
  viseme opens the lips as far as the speaker typically does. (The first library also mixed
  IMM's state-6 "free expression" photos into viseme A; they are not speech, and IMM has no
  inner lips, so they are left out.)
* expr:smile and the head turns: the IMM face database (core.character.demo_ftf.imm_ftfs).
* The rest (the other expressions, head pitch, a viseme with too few GRID samples): FAP
  semantics applied to the GRID neutral face; each such file says so in its "derived" note.
"""
from __future__ import annotations

from pathlib import Path

from core.character import grid_visemes
from core.character.demo_ftf import (EXPRESSIONS, MIN_SAMPLES, SILENCE_NOTE, THESIS_VISEMES,
                                     derived, imm_ftfs, silence)
from core.character.ftf_library import save_ftf
from core.errors import ShowFaceError


def build_library(ftf_dir: Path, data: Path, progress=None) -> dict:
    """Write every FTF of the demo library into ftf_dir (old FTF files there are removed).
    Returns {"sources": state -> how it was made, "openings": grid_visemes.opening_table}."""
    ftf_dir.mkdir(parents=True, exist_ok=True)
    for old in ftf_dir.glob("*.json"):
        old.unlink()
    sources: dict[str, str] = {}
    imm, grid = data / "imm_face_db", data / "grid_s1"
    samples = grid_visemes.viseme_samples(grid, progress=progress) if grid.is_dir() else {}
    firsts = [s[0].neutral for s in samples.values() if s]
    neutral = firsts[0] if firsts else None
    if neutral is None and imm.is_dir():
        from core.face.imm import load_subject
        neutral = load_subject(imm, 1, 1, estimate=True)
    if neutral is None:
        raise ShowFaceError("no model data to learn the demo FTFs from", file=data,
                            hint="../shared/data must hold imm_face_db and grid_s1")
    learned = {}

    def save(ftf, source: str, note: str | None = None):
        save_ftf(ftf_dir, ftf, note)
        sources[ftf.state] = source

    save(silence(neutral), "the neutral face itself", SILENCE_NOTE)
    for vis in THESIS_VISEMES:
        state, got = f"viseme:{vis}", samples.get(vis, [])
        if len(got) >= MIN_SAMPLES:
            learned[state] = grid_visemes.learn_viseme(got, state)
            save(learned[state], f"learned: {len(got)} GRID s1 frames at the viseme's peak")
        else:
            note = f"derived from MPEG-4 FAP semantics (only {len(got)} model samples)"
            save(derived(neutral, "viseme", vis, state), note, note)
    if imm.is_dir():
        for ftf, source in imm_ftfs(imm):
            save(ftf, source)
    for e in EXPRESSIONS:
        if f"expr:{e}" not in sources:
            note = "derived from MPEG-4 FAP semantics (no model photo of this expression)"
            save(derived(neutral, "expr", e, f"expr:{e}"), note, note)
    for state in ("head:yaw+30", "head:yaw-30", "head:pitch+20", "head:pitch-20"):
        if state not in sources:
            note = "derived from MPEG-4 FAP semantics (a rotation of the head sphere)"
            save(derived(neutral, "head", state.split(":")[1], state), note, note)
    return {"sources": sources, "openings": grid_visemes.opening_table(samples, learned)}

"""The parts of the demo character's FTF library that do not come from GRID video
(core.character.demo_library puts them together with core.character.grid_visemes' visemes):

* IMM face database (20 people): state 2 smile -> expr:smile; state 3 / 4 (head turned ~30° to
  the subject's right / left) -> head:yaw-30 / head:yaw+30.
* The rest (the other expressions, head pitch, and any viseme with too few GRID samples) comes
  from the FAP semantics of core.render.fap_semantics, applied to the neutral face; each such
  file says so in its "derived" field; viseme:NULL is the neutral face itself.
"""
from __future__ import annotations

from pathlib import Path

from core.errors import ShowFaceError
from core.face.features import FaceFeatures

THESIS_VISEMES = ("A", "a", "E", "e", "i", "m", "n", "o", "u", "v")
EXPRESSIONS = ("smile", "anger", "surprise", "sadness", "fear", "disgust")
MIN_SAMPLES = 6


# ---- IMM -------------------------------------------------------------------------------------
def _imm_pairs(imm: Path, state: int):
    from core.face.imm import load_subject, subjects
    pairs, names = [], []
    for s in subjects(imm):
        try:
            pairs.append((load_subject(imm, s, 1, estimate=True), load_subject(imm, s, state, estimate=True)))
            names.append(f"IMM {s:02d}-{state}")
        except ShowFaceError:
            continue
    return pairs, names


def imm_ftfs(imm: Path):
    """expr:smile and the head turns from the IMM pairs. A turn keeps the head's motion: its
    rigid part is the turn itself, which removing it (as for an expression) would cancel."""
    from core.face.ftf import learn
    pairs, names = _imm_pairs(imm, 2)
    yield learn(pairs, "expr:smile", models=names), f"learned: {len(pairs)} IMM pairs"
    right, right_names = _imm_pairs(imm, 3)
    left, left_names = _imm_pairs(imm, 4)
    # each turn also learns from the mirror image of the other one: what is not a turn (people
    # shift in their chair between shots) then cancels
    for state, pairs, names, other in (("head:yaw-30", right, right_names, left),
                                       ("head:yaw+30", left, left_names, right)):
        yield (learn(pairs, state, models=names, rigid=None, mirrored_pairs=other),
               f"learned: {len(pairs)} IMM pairs + {len(other)} mirrored, head motion kept")


# ---- derived from FAP semantics --------------------------------------------------------------
def derived(neutral: FaceFeatures, kind: str, name: str, state: str):
    from core.face.ftf import learn_pair
    from core.render.fap_semantics import FaceFrame, target_features
    frame = FaceFrame(neutral)
    vis = {name: 1.0} if kind == "viseme" else {}
    expr = {name: 1.0} if kind == "expr" else {}
    head = {name.split("+")[0].split("-")[0]: float(name[len(name.rstrip("0123456789+-")):])} \
        if kind == "head" else {}
    dst = target_features(neutral, frame, vis, expr, head, {})
    return learn_pair(neutral, dst, state, rigid=None, model="MPEG-4 FAP semantics")


SILENCE_NOTE = "NULL (silence) is the neutral face: a zero mapping, so the library has all 11"


def silence(neutral: FaceFeatures):
    from core.face.ftf import learn_pair
    return learn_pair(neutral, neutral, "viseme:NULL", rigid=None, model="neutral")

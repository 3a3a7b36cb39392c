"""The demo character's FTF library, learned from real model photos where a state is shown in
../shared/data, derived from MPEG-4 FAP semantics where none is.

* IMM face database (20 people): state 2 smile -> expr:smile; state 3 / 4 (head turned ~30° to
  the subject's right / left) -> head:yaw-30 / head:yaw+30; state 6 where the mouth is open ->
  viseme:A with the GRID samples below.
* GRID corpus, speaker s1: the video frame at each phoneme's time, the phoneme times
  approximated from the align file's word times and eSpeak's phonemes of the word (spread over
  the word in proportion to eSpeak's own durations); dlib's landmarks on that frame against the
  clip's silent first frame -> the visemes (thesis Table 4-1) those phonemes map to.
* The rest (the other expressions, head pitch, and any viseme with too few GRID samples) comes
  from the FAP semantics of core.render.fap_semantics, applied to the GRID neutral face; each such
  file says so in its "derived" field.
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from core.character.ftf_library import save_ftf
from core.errors import ShowFaceError
from core.face.features import FaceFeatures

THESIS_VISEMES = ("A", "a", "E", "e", "i", "m", "n", "o", "u", "v")
EXPRESSIONS = ("smile", "anger", "surprise", "sadness", "fear", "disgust")
MIN_SAMPLES = 6
MAX_SAMPLES = 30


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


def _outer_mouth_ratio(f: FaceFeatures) -> float:
    top, bottom = f.lines["HighLipTop"].points, f.lines["LowLipBottom"].points
    width = float(np.ptp(np.concatenate([top, bottom])[:, 0]))
    return float((bottom[:, 1].max() - top[:, 1].min()) / max(width, 1e-6))


def imm_open_mouth_pairs(imm: Path):
    """IMM state-6 photos whose mouth is clearly open (taller than 1.6x the neutral mouth)."""
    pairs, names = _imm_pairs(imm, 6)
    keep = [(p, n) for p, n in zip(pairs, names)
            if _outer_mouth_ratio(p[1]) > 1.6 * _outer_mouth_ratio(p[0])]
    return [p for p, _ in keep], [n for _, n in keep]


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


# ---- GRID ------------------------------------------------------------------------------------
def read_align(path: Path) -> list[tuple[float, float, str]]:
    """(start_ms, end_ms, word); align units are 1/25000 s."""
    rows = []
    for line in path.read_text().split("\n"):
        parts = line.split()
        if len(parts) == 3:
            rows.append((int(parts[0]) / 25.0, int(parts[1]) / 25.0, parts[2]))
    return rows


def phoneme_times(words, voice) -> list[tuple[str, float]]:
    """(thesis viseme, time ms) at the middle of each phoneme of each spoken word."""
    from core.speech.visemes import is_pause, thesis_viseme
    out = []
    for start, end, word in words:
        if word in ("sil", "sp"):
            continue
        utt = voice.synthesize(word)
        phs = [p for p in utt.phonemes if not is_pause(p.symbol)]
        if not phs:
            continue
        a, b = phs[0].start_ms, phs[-1].end_ms
        for p in phs:
            mid = ((p.start_ms + p.end_ms) / 2 - a) / max(b - a, 1e-6)
            out.append((thesis_viseme(p.symbol), start + mid * (end - start)))
    return out


def _frames(video: Path, wanted: set[int]) -> dict[int, np.ndarray]:
    import av  # noqa: PLC0415
    got = {}
    with av.open(str(video)) as c:
        for i, frame in enumerate(c.decode(video=0)):
            if i in wanted:
                got[i] = frame.to_ndarray(format="rgb24")
            if i >= max(wanted):
                break
    return got


def grid_viseme_pairs(grid: Path, voice, detect) -> dict[str, list]:
    """viseme -> [(neutral features, viseme features, model name)] from every GRID clip."""
    samples: dict[str, list] = defaultdict(list)
    for align in sorted((grid / "align").glob("*.align")):
        video = grid / "video" / f"{align.stem}.mpg"
        if not video.is_file():
            continue
        words = read_align(align)
        times = phoneme_times(words, voice)
        # the neutral face: the middle of the leading silence, mouth at rest
        neutral_frame = int(round(words[0][1] / 2 / 40.0)) if words and words[0][2] == "sil" else 0
        wanted = {neutral_frame} | {int(round(t / 40.0)) for _, t in times}
        frames = _frames(video, wanted)
        try:
            neutral = detect(frames[neutral_frame])
        except (ShowFaceError, KeyError):
            continue
        for vis, t in times:
            k = int(round(t / 40.0))
            if k not in frames or vis == "NULL" or len(samples[vis]) >= MAX_SAMPLES:
                continue
            try:
                samples[vis].append((neutral, detect(frames[k]), f"GRID s1 {align.stem}@{k}"))
            except ShowFaceError:
                continue
    return samples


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


# ---- the library -----------------------------------------------------------------------------
def build_library(ftf_dir: Path, data: Path) -> dict:
    from core.character.build_demo import detect_features
    from core.face.ftf import learn
    from core.render.parts import load_voice

    ftf_dir.mkdir(parents=True, exist_ok=True)
    for old in ftf_dir.glob("*.json"):
        old.unlink()
    summary: dict[str, str] = {}
    imm, grid = data / "imm_face_db", data / "grid_s1"
    neutral = None
    grid_samples: dict[str, list] = {}
    if grid.is_dir():
        grid_samples = grid_viseme_pairs(grid, load_voice("espeak:en-us"), detect_features)
        firsts = [s[0][0] for s in grid_samples.values() if s]
        neutral = firsts[0] if firsts else None
    if neutral is None and imm.is_dir():
        from core.face.imm import load_subject
        neutral = load_subject(imm, 1, 1, estimate=True)
    if neutral is None:
        raise ShowFaceError("no model data to learn the demo FTFs from", file=data,
                            hint="../shared/data must hold imm_face_db and grid_s1")

    def save(ftf, source: str, note: str | None = None):
        save_ftf(ftf_dir, ftf, note)
        summary[ftf.state] = source

    save(silence(neutral), "the neutral face itself", SILENCE_NOTE)
    open_pairs, open_names = imm_open_mouth_pairs(imm) if imm.is_dir() else ([], [])
    for vis in THESIS_VISEMES:
        state = f"viseme:{vis}"
        pairs = [(a, b) for a, b, _ in grid_samples.get(vis, [])]
        names = [n for _, _, n in grid_samples.get(vis, [])]
        if vis == "A" and open_pairs:
            pairs, names = pairs + open_pairs, names + open_names
        if len(pairs) >= MIN_SAMPLES:
            save(learn(pairs, state, models=names), f"learned: {len(pairs)} pairs "
                 f"({sum(n.startswith('GRID') for n in names)} GRID, "
                 f"{sum(n.startswith('IMM') for n in names)} IMM)")
        else:
            note = f"derived from MPEG-4 FAP semantics (only {len(pairs)} model samples)"
            save(derived(neutral, "viseme", vis, state), note, note)
    if imm.is_dir():
        for ftf, source in imm_ftfs(imm):
            save(ftf, source)
    for e in EXPRESSIONS:
        if f"expr:{e}" not in summary:
            note = "derived from MPEG-4 FAP semantics (no model photo of this expression)"
            save(derived(neutral, "expr", e, f"expr:{e}"), note, note)
    for state in ("head:yaw+30", "head:yaw-30", "head:pitch+20", "head:pitch-20"):
        if state not in summary:
            note = "derived from MPEG-4 FAP semantics (a rotation of the head sphere)"
            save(derived(neutral, "head", state.split(":")[1], state), note, note)
    return summary

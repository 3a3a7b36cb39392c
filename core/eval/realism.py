"""`showface eval realism`: thesis §6.1.2.1's three feature-based measures of realism, on people
photographed in several states (the IMM layout), for every generator and the untransformed
photo as the floor.

Leave-one-out: each target person's transformation is learned from all the other people chosen
(FTFs for `fix`, carried optical flow for `morph`, core.eval.flow_transfer) and applied to the
target's neutral photo; the result is compared with the target's real photo of that state:
  * eq. 6.2: feature distance after a similarity alignment, in the target's inter-ocular units,
    over the annotated lines (and per facial region);
  * eq. 6.1: regional image distance, 1 - SSIM per facial region, weighted (regions from the
    real photo's features; the generated image is first moved onto the real face by the
    similarity between their features);
  * geometric validity: the physical rules of core.eval.measures (eye corners stay level under a
    turn, features in their vertical order, ...), the share of the image where the warp folds
    over, and the mouth corners' left/right asymmetry against the real photo's.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.eval import flow_transfer
from core.eval.imaging import RegionFix, align_image, folded_fraction, read_rgb
from core.eval.measures import feature_distances, geometric_validity, regional_distance
from core.eval.progress import Steps, shown_path
from core.eval.transfer import STATE_KEYS, STATES
from core.face import ftf as ftf_mod
from core.face.align import face_frame, interocular
from core.face.features import FaceFeatures
from core.face.imm import ANNOTATED_LINES, imm_path, load_asf, subjects as imm_subjects

DEFAULT_STATES = ("smile", "turn_right", "turn_left")
GENERATORS = ("fix", "morph")
FLOOR = "none"  # the untransformed neutral photo
# eq. 6.2's feature sets k, each the IMM lines of one facial region
FEATURE_REGIONS = {"mouth": ("HighLipTop", "LowLipBottom"),
                   "eyes": ("LeftEyeTop", "LeftEyeBottom", "RightEyeTop", "RightEyeBottom"),
                   "brows": ("LeftBrowTop", "RightBrowTop"), "nose": ("Nose",), "jaw": ("Head",)}


@dataclass
class Person:
    number: int
    photos: dict[int, np.ndarray] = field(default_factory=dict)
    annotated: dict[int, FaceFeatures] = field(default_factory=dict)   # IMM's own points
    complete: dict[int, FaceFeatures] = field(default_factory=dict)    # with estimated lines


def load_person(imm_dir: Path, number: int, states: list[int]) -> Person:
    p = Person(number)
    for s in [1, *states]:
        asf = imm_path(imm_dir, number, s)
        p.photos[s] = read_rgb(asf.with_suffix(".jpg"))
        h, w = p.photos[s].shape[:2]
        p.annotated[s] = load_asf(asf, (w, h))
        p.complete[s] = load_asf(asf, (w, h), estimate=True)
    return p


def choose_subjects(imm_dir: Path, subjects: int | list[int] | None) -> list[int]:
    if not imm_dir.is_dir():
        raise ShowFaceError("not a folder", file=imm_dir,
                            hint="give the IMM face database folder (NN-Kg.jpg with NN-Kg.asf)")
    found = imm_subjects(imm_dir)
    if not found:
        raise ShowFaceError("no IMM landmark files (NN-Kg.asf) here", file=imm_dir)
    if isinstance(subjects, int):
        chosen = found[:subjects]
    else:
        chosen = [s for s in (subjects or found) if s in found]
    if len(chosen) < 2:
        raise ShowFaceError(f"realism needs at least two people; {len(chosen)} found", file=imm_dir)
    return chosen


def as_annotated(f: FaceFeatures, like: FaceFeatures) -> FaceFeatures:
    """`f` (complete features, Head closed over an estimated crown) cut back to the lines IMM
    annotates, with Head the jaw again: the jaw sits in the middle of the closed Head
    (core.face.segments.complete puts equal arcs either side)."""
    out = FaceFeatures({n: f.lines[n].copy() for n in like.lines if n in f.lines},
                       {}, f.image, f.size)
    head, jaw = out.lines.get("Head"), like.lines.get("Head")
    if head is not None and jaw is not None and len(head.points) > len(jaw.points):
        k = (len(head.points) - len(jaw.points)) // 2
        out.lines["Head"] = type(head)(head.points[k:k + len(jaw.points)].copy(),
                                       list(jaw.control))
    return out


def mouth_asymmetry(f: FaceFeatures, neutral: FaceFeatures) -> float:
    """|rise of the subject's left mouth corner - rise of the right one|, in the neutral face
    frame (IOD units): a smile lifts both corners about alike."""
    frame = face_frame(neutral)
    a = frame.apply(f.lines["HighLipTop"].points[[0, -1]])
    b = frame.apply(neutral.lines["HighLipTop"].points[[0, -1]])
    rise = b[:, 1] - a[:, 1]
    return float(abs(rise[0] - rise[1]))


def _measure(pred: FaceFeatures, image: np.ndarray, real: FaceFeatures, real_img: np.ndarray,
             neutral: FaceFeatures, unit: float) -> dict:
    pred = as_annotated(pred, real)
    d = feature_distances(pred, real, ANNOTATED_LINES, align_lines=ANNOTATED_LINES, unit=unit)
    w = {n: len(real.lines[n].points) for n in d}
    total = sum(w[n] * d[n] for n in d) / sum(w.values())
    regions = {k: float(np.mean([d[n] for n in lines if n in d]))
               for k, lines in FEATURE_REGIONS.items() if any(n in d for n in lines)}
    h, wid = real_img.shape[:2]
    aligned = align_image(image, pred, real, ANNOTATED_LINES, (wid, h))
    img = regional_distance(aligned, real_img, real)
    v = geometric_validity(pred, neutral)
    return {"feature_D": float(total), "feature_D_px": float(total * unit),
            "feature_D_width": float(total * unit / wid), "feature_regions": regions,
            "image_D": img["D"], "image_regions": img["regions"], "valid": v.ok, "failed": v.failed(),
            "eye_tilt_deg": float(v.checks.get("eye_corners_level", (True, 0.0))[1]),
            "mouth_asymmetry": mouth_asymmetry(pred, neutral), "aligned": aligned}


def _summary(rows: list[dict], floor_rows: list[dict]) -> dict:
    mean = lambda key: float(np.mean([r[key] for r in rows]))
    failed: dict[str, int] = {}
    for r in rows:
        for n in r["failed"]:
            failed[n] = failed.get(n, 0) + 1
    regions = {k: float(np.mean([r["feature_regions"][k] for r in rows]))
               for k in rows[0]["feature_regions"]}
    img_regions = {k: float(np.mean([r["image_regions"].get(k, np.nan) for r in rows]))
                   for k in rows[0]["image_regions"]}
    return {"feature_D_iod": mean("feature_D"), "feature_D_px": mean("feature_D_px"),
            "feature_D_image_width": mean("feature_D_width"),
            "feature_D_iod_median": float(np.median([r["feature_D"] for r in rows])),
            "feature_ratio_to_floor": float(np.mean([r["feature_D"] / f["feature_D"]
                                                     for r, f in zip(rows, floor_rows)])),
            "feature_regions_iod": regions, "image_D": mean("image_D"),
            "image_regions": img_regions,
            "validity_pass": float(np.mean([r["valid"] for r in rows])), "validity_failed": failed,
            "abs_eye_tilt_deg": float(np.mean([abs(r["eye_tilt_deg"]) for r in rows])),
            "mouth_asymmetry_iod": mean("mouth_asymmetry"),
            "folded_fraction": mean("folded")}


def run_realism(imm_dir: str | Path, *, subjects: int | list[int] | None = None,
                generators=GENERATORS, states=DEFAULT_STATES, strip_people: int = 2,
                progress=None, cancelled=None, note=None) -> dict:
    """The realism evaluation; returns the numbers (JSON-ready, under "results") and the
    pictures for the report (under "pictures": per (person, state) the base, generated and
    real images)."""
    imm_dir = Path(imm_dir)
    generators = [g for g in generators if g != FLOOR]
    unknown = [g for g in generators if g not in GENERATORS]
    if unknown:
        raise ShowFaceError(f"unknown generator {unknown[0]!r} for realism",
                            hint="use " + ", ".join(GENERATORS))
    codes = []
    for s in states:
        if s not in STATES:
            raise ShowFaceError(f"unknown IMM state {s!r}", hint="use " + ", ".join(STATES))
        codes.append(STATES[s])
    people_ids = choose_subjects(imm_dir, subjects)
    steps = Steps(len(people_ids) * (1 + len(states) * (1 + len(generators))), progress,
                  cancelled, note)
    people = {}
    for n in people_ids:
        people[n] = load_person(imm_dir, n, codes)
        steps.step(f"read person {n:02d}")
    flows: dict = {}  # (model, state) -> its FlowMorph
    rows = {s: {g: [] for g in (FLOOR, *generators)} for s in states}
    real_valid = {s: [] for s in states}
    real_asym = {s: [] for s in states}
    pictures = []
    for t in people_ids:
        tp = people[t]
        base, base_f = tp.photos[1], tp.complete[1]
        unit = interocular(tp.annotated[1])
        fixer = RegionFix(base, base_f) if "fix" in generators else None
        for s, code in zip(states, codes):
            models = [m for m in people_ids if m != t]
            real, real_img = tp.annotated[code], tp.photos[code]
            out = {FLOOR: (base_f, base, 0.0)}
            if "fix" in generators:
                other = {3: 4, 4: 3}.get(code)
                f = ftf_mod.learn([(people[m].complete[1], people[m].complete[code]) for m in models],
                                  STATE_KEYS[code], models=[str(m) for m in models],
                                  mirrored_pairs=[(people[m].complete[1], people[m].complete[other])
                                                  for m in models if other in people[m].complete]
                                  if other else None)
                pred = ftf_mod.apply(f, base_f)
                img, maps = fixer.warp(pred)
                out["fix"] = (pred, img, folded_fraction(*maps))
                steps.step(f"person {t:02d} {s}: fix")
            if "morph" in generators:
                carried = []
                for m in models:
                    mp = people[m]
                    if (m, code) not in flows:
                        flows[(m, code)] = flow_transfer.model_flow(
                            mp.photos[1], mp.annotated[1], mp.photos[code], mp.annotated[code])
                    carried.append(flow_transfer.carried_flow(flows[(m, code)], base,
                                                              tp.annotated[1]))
                img, moved, maps = flow_transfer.apply_flow(base, base_f,
                                                            flow_transfer.combine(carried))
                out["morph"] = (moved, img, folded_fraction(*maps))
                steps.step(f"person {t:02d} {s}: morph")
            measured = {}
            for g, (pred, img, folded) in out.items():
                r = _measure(pred, img, real, real_img, tp.complete[1], unit)
                r["folded"] = folded
                measured[g] = r
                rows[s][g].append({"subject": t, **{k: v for k, v in r.items() if k != "aligned"}})
            real_valid[s].append(geometric_validity(real, tp.annotated[1]).ok)
            real_asym[s].append(mouth_asymmetry(real, tp.annotated[1]))
            if len(pictures) < strip_people * len(states) and people_ids.index(t) < strip_people:
                pictures.append({"subject": t, "state": s, "base": base, "real": real_img,
                                 **{g: out[g][1] for g in generators},
                                 "real_features": real, "base_features": tp.annotated[1],
                                 "features": {g: out[g][0] for g in generators}})
            steps.step(f"person {t:02d} {s}: measured")
    per_state = {s: {g: _summary(rows[s][g], rows[s][FLOOR]) for g in rows[s]} for s in states}
    for s in states:
        per_state[s]["real_photo_validity_pass"] = float(np.mean(real_valid[s]))
        per_state[s]["real_photo_mouth_asymmetry_iod"] = float(np.mean(real_asym[s]))
    per_person = {s: {g: {str(r["subject"]): r["feature_D"] for r in rows[s][g]} for g in rows[s]}
                  for s in states}
    per_person_image = {s: {g: {str(r["subject"]): r["image_D"] for r in rows[s][g]}
                            for g in rows[s]} for s in states}
    results = {"data": shown_path(imm_dir), "subjects": people_ids, "states": list(states),
               "state_codes": dict(zip(states, codes)), "generators": [FLOOR, *generators],
               "learning": "leave-one-out over the chosen subjects",
               "feature_unit": "inter-ocular distance of the target's neutral photo",
               "per_state": per_state, "per_person_feature_D": per_person,
               "per_person_image_D": per_person_image}
    return {"results": results, "pictures": pictures}

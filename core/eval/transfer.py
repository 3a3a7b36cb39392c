"""The FTF transfer experiment on the IMM photos (issue 3's key result).

Learn an FTF from model people (their neutral photo -> a state) and apply it to a target
person's neutral features; compare with the target's real features in that state. Error =
eq. 6.2 feature distance after a least-squares similarity alignment, in the target's (neutral)
inter-ocular units; smiles are compared on the lips, head turns on every annotated line. The
untransformed error compares the target's neutral features themselves.

The alignment (align="auto") is fitted on the lines the action does not move, so that it removes
where the head sits in the other photo and nothing else: for an expression the eyes, brows and
nose (EXPRESSION_STABLE_LINES; fitting on the lips too would let the alignment slide the
predicted lips towards the real ones and hide part of their error), for a head turn, which moves
every feature, all annotated lines. align="stable" or "all" forces one of the two for every
state (the test reports both).
mode "outline" (default) measures the Head outline as a curve (its points slide along the
silhouette when the head turns) and every other line point by point; "points" measures all
point by point; "curve" all as curves (see core.eval.measures).

ratio_mean is the mean over trials of error(transformed) / error(untransformed); ratio_of_means
is mean(error transformed) / mean(error untransformed). A trial is one (target, model set): with
n_models = 1 every other person serves once as the model of every target; with n_models >=
people - 1 it is leave-one-out (all others model each target); in between, `draws` random model
sets per target. A model person learns from both of his neutral photos (MODEL_NEUTRALS: IMM 1
and 5, each marked on its own) to the state; with one model person an expression's lips go
through core.face.lip_prior (lip_shape overrides it). valid is the fraction of transformed
feature sets that pass the geometric validity checks of §6.1.2.1 (core.eval.measures.geometric_validity, against the neutral face).
"""
from __future__ import annotations

import random
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.eval.measures import EXPRESSION_STABLE_LINES, feature_distance, geometric_validity
from core.face import ftf as ftf_mod
from core.face.align import interocular
from core.face.features import FaceFeatures
from core.face.imm import ANNOTATED_LINES, LIP_LINES, load_subject, subjects as imm_subjects

STATES = {"smile": 2, "turn_right": 3, "turn_left": 4, "expression": 6}
STATE_KEYS = {2: "expr:smile", 3: "head:yaw-30", 4: "head:yaw+30", 6: "expr:free"}
# a model person's neutral photos: frontal (1) and the same pose lit from the side (5), each
# marked on its own; learning from both halves the model's marking noise (the target keeps 1)
MODEL_NEUTRALS = (1, 5)
ALIGNS = ("auto", "stable", "all")


def alignment_lines(state: int, align: str = "auto") -> tuple[str, ...]:
    """The lines the evaluation's similarity alignment is fitted on (see the module doc)."""
    if align not in ALIGNS:
        raise ShowFaceError(f"unknown alignment {align!r}; use {', '.join(ALIGNS)}")
    if align == "auto":
        align = "all" if STATE_KEYS.get(state, "").startswith("head:") else "stable"
    if align == "all":
        return ANNOTATED_LINES
    return tuple(n for n in EXPRESSION_STABLE_LINES if n in ANNOTATED_LINES)


def plain_difference(pairs: list[tuple[FaceFeatures, FaceFeatures]], base: FaceFeatures) -> FaceFeatures:
    """The yardstick: F_b + mean(F_d - F_s) in raw pixels, no motion removal, no normalization."""
    out = base.copy()
    for n, line in out.lines.items():
        line.points = line.points + np.mean([d.lines[n].points - s.lines[n].points
                                             for s, d in pairs], axis=0)
    return out


def transfer_experiment(imm_dir: str | Path, state: int | str, n_models: int = 1, *,
                        subjects: list[int] | None = None, lines: tuple[str, ...] | None = None,
                        method: str = "fix", combine: str = "trimmed",
                        rigid: str | None = "similarity", scaling: str = "proportions",
                        symmetric: bool | None = None, mirror_turns: bool = True,
                        mode: str = "outline", align: str = "auto", draws: int = 3,
                        seed: int = 0, neutrals: tuple[int, ...] = MODEL_NEUTRALS,
                        lip_shape: float | None = None) -> dict:
    """Run the experiment; returns ratios, mean errors and per-target ratios."""
    state = STATES.get(state, state) if isinstance(state, str) else state
    if state not in STATE_KEYS:
        raise ShowFaceError(f"unknown IMM state {state!r}; use 2, 3, 4, 6 or {', '.join(STATES)}")
    people = subjects or imm_subjects(imm_dir)
    if len(people) < 2:
        raise ShowFaceError("the transfer experiment needs at least two people", file=imm_dir)
    lines = lines or (LIP_LINES if state == 2 else ANNOTATED_LINES)
    on = alignment_lines(state, align)
    neutral = {p: load_subject(imm_dir, p, 1) for p in people}
    model_neutral = {(p, k): neutral[p] if k == 1 else load_subject(imm_dir, p, k)
                     for p in people for k in neutrals}
    moved = {p: load_subject(imm_dir, p, state) for p in people}
    # the other head turn of the same model people, mirrored, is a second sample of this one
    other = {3: 4, 4: 3}.get(state) if mirror_turns else None
    opposite = {p: load_subject(imm_dir, p, other) for p in people} if other else {}
    rng = random.Random(seed)
    trials = []
    for t in people:
        others = [p for p in people if p != t]
        if n_models <= 1:
            model_sets = [[m] for m in others]
        elif n_models >= len(others):
            model_sets = [others]
        else:
            model_sets = [rng.sample(others, n_models) for _ in range(draws)]
        unit = interocular(neutral[t])
        e_u = feature_distance(neutral[t], moved[t], lines, align_lines=on, unit=unit,
                                  mode=mode)
        for ms in model_sets:
            pairs = [(model_neutral[m, k], moved[m]) for m in ms for k in neutrals]
            names = [str(m) for m in ms for _ in neutrals]
            if method == "plain":
                pred = plain_difference(pairs, neutral[t])
            else:
                f = ftf_mod.learn(pairs, STATE_KEYS[state], rigid=rigid, scaling=scaling,
                                  combine=combine, models=names, symmetric=symmetric,
                                  lip_shape=lip_shape,
                                  mirrored_pairs=[(model_neutral[m, k], opposite[m])
                                                  for m in ms for k in neutrals]
                                  if opposite else None)
                pred = ftf_mod.apply(f, neutral[t])
            e_t = feature_distance(pred, moved[t], lines, align_lines=on, unit=unit,
                                  mode=mode)
            trials.append((t, e_t, e_u, geometric_validity(pred, neutral[t]).ok))
    valid = float(np.mean([x[3] for x in trials]))
    e_t = np.array([x[1] for x in trials])
    e_u = np.array([x[2] for x in trials])
    per_target = {}
    for t in people:
        r = [a / b for tt, a, b, _ in trials if tt == t]
        per_target[t] = float(np.mean(r))
    return {"state": state, "key": STATE_KEYS[state], "method": method, "n_models": n_models,
            "people": len(people), "trials": len(trials), "lines": list(lines), "mode": mode,
            "align": align, "align_lines": list(on),
            "ratio_mean": float(np.mean(e_t / e_u)), "ratio_of_means": float(e_t.mean() / e_u.mean()),
            "error_transformed": float(e_t.mean()), "error_untransformed": float(e_u.mean()),
            "valid": valid, "per_target": per_target}


def _read_rgb(path: Path) -> np.ndarray:
    import cv2
    img = cv2.imread(str(path), cv2.IMREAD_COLOR) if Path(path).is_file() else None
    if img is None:
        raise ShowFaceError("cannot read the photo", file=path)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def image_transfer_experiment(imm_dir: str | Path, state: int | str,
                              targets: list[int] | None = None,
                              subjects: list[int] | None = None) -> dict:
    """Eq. 6.1 on images: learn on every other person, warp the target's neutral photo with
    core.face.warp to the transformed features, and compare it region by region (1 - SSIM) with
    the target's real photo in that state, moved (similarity on the annotated lines) so its
    face lies on the transformed features. The untransformed error compares the neutral photo
    with the real one moved onto the neutral features."""
    import cv2
    from core.eval.measures import regional_distance
    from core.face.align import fit_similarity
    from core.face.imm import imm_path
    from core.face.warp import warp_image
    state = STATES.get(state, state) if isinstance(state, str) else state
    people = subjects or imm_subjects(imm_dir)
    targets = targets or people[:3]
    neutral = {p: load_subject(imm_dir, p, 1) for p in people}
    moved = {p: load_subject(imm_dir, p, state) for p in people}

    def onto(real_img, real_f: FaceFeatures, f: FaceFeatures) -> np.ndarray:
        a = np.concatenate([real_f.lines[n].points for n in ANNOTATED_LINES])
        b = np.concatenate([f.lines[n].points for n in ANNOTATED_LINES])
        s = fit_similarity(a, b)
        m = np.hstack([s.matrix, [[s.tx], [s.ty]]])
        h, w = real_img.shape[:2]
        return cv2.warpAffine(real_img, m, (w, h), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REFLECT)
    rows = []
    for t in targets:
        pairs = [(neutral[m], moved[m]) for m in people if m != t]
        f = ftf_mod.learn(pairs, STATE_KEYS[state])
        pred = ftf_mod.apply(f, neutral[t])
        base_img = _read_rgb(imm_path(imm_dir, t, 1).with_suffix(".jpg"))
        real_img = _read_rgb(imm_path(imm_dir, t, state).with_suffix(".jpg"))
        warped = warp_image(base_img, neutral[t], pred)
        d_t = regional_distance(warped, onto(real_img, moved[t], pred), pred)
        d_u = regional_distance(base_img, onto(real_img, moved[t], neutral[t]), neutral[t])
        rows.append((t, d_t, d_u))
    return {"state": state, "targets": [r[0] for r in rows],
            "D_transformed": float(np.mean([r[1]["D"] for r in rows])),
            "D_untransformed": float(np.mean([r[2]["D"] for r in rows])),
            "regions_transformed": {k: float(np.mean([r[1]["regions"][k] for r in rows]))
                                    for k in rows[0][1]["regions"]},
            "regions_untransformed": {k: float(np.mean([r[2]["regions"][k] for r in rows]))
                                      for k in rows[0][2]["regions"]}}


# the issue's cells: (state, model people) -> the bound on the ratio of summed errors
ISSUE_BOUNDS = {("smile", 1): 0.75, ("turn_right", 1): 0.70, ("turn_left", 1): 0.70,
                ("smile", 19): 0.70, ("turn_right", 19): 0.50, ("turn_left", 19): 0.50}


def transfer_table(imm_dir: str | Path, subjects: list[int] | None = None) -> list[dict]:
    """Every cell of ISSUE_BOUNDS, FIX and the plain-difference yardstick in the same run.
    With fewer people, "19" means every other person (leave-one-out)."""
    rows = []
    for (state, n), bound in ISSUE_BOUNDS.items():
        fix = transfer_experiment(imm_dir, state, n, subjects=subjects)
        plain = transfer_experiment(imm_dir, state, n, subjects=subjects, method="plain")
        rows.append({"state": state, "models": "one" if n == 1 else "all others",
                     "people": fix["people"], "bound": bound,
                     "fix_ratio_of_means": fix["ratio_of_means"],
                     "fix_ratio_mean": fix["ratio_mean"],
                     "plain_ratio_of_means": plain["ratio_of_means"],
                     "plain_ratio_mean": plain["ratio_mean"],
                     "error_untransformed": fix["error_untransformed"],
                     "valid": fix["valid"], "met": fix["ratio_of_means"] <= bound})
    return rows


def format_table(rows: list[dict]) -> str:
    out = ["FTF transfer on IMM (eq. 6.2 after similarity alignment, inter-ocular units):",
           "transformed error / untransformed error, summed over trials (mean of per-trial ratios)",
           f"{'state':11s} {'models':10s} {'fix':>15s} {'plain diff.':>15s} {'bound':>6s}  met"]
    for r in rows:
        out.append(f"{r['state']:11s} {r['models']:10s} "
                   f"{r['fix_ratio_of_means']:6.3f} ({r['fix_ratio_mean']:.3f}) "
                   f"{r['plain_ratio_of_means']:6.3f} ({r['plain_ratio_mean']:.3f}) "
                   f"{r['bound']:6.2f}  {'yes' if r['met'] else 'NO'}")
    return "\n".join(out)

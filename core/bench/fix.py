"""`showface bench fix`: one FIX frame against a bare cv2.remap and skimage's piecewise-affine
warp, in one run on the same 512×512 image (skimage.data.astronaut, public domain).

The astronaut's features come from dlib's 68-point detector when it is installed (the `detect`
extra), else from IMM subject 01's landmarks fitted into the face box. Every frame warps to a
new random mix of five displacement patterns (smile, open mouth, brows up, blink, head turn).
Precomputation (the sparse weights) is timed once and reported apart.

The FIX frame and the remap are interleaved frame by frame; ratios are given as the best of
each, the median of the paired ratios (wall time) and the ratio of median process-CPU times
(what the work costs whatever else the machine runs). The warp remaps only the box where its
field can move pixels (fix_remapped_share of the image); imm_* repeats the comparison on an IMM
photo whose face fills it, so the box is the whole image.
"""
from __future__ import annotations

import os
import time

import cv2
import numpy as np
from skimage import data
from skimage.transform import PiecewiseAffineTransform, warp as sk_warp

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine
from core.face.regions import face_frame
from core.face.warp import FixWarper, target_points

# dlib's 68 points -> our lines, image left to right (Head: clockwise from the image right)
DLIB_LINES = {
    "Head": list(range(16, -1, -1)),
    "RightBrowTop": [17, 18, 19, 20, 21], "LeftBrowTop": [22, 23, 24, 25, 26],
    "RightEyeTop": [36, 37, 38, 39], "RightEyeBottom": [36, 41, 40, 39],
    "LeftEyeTop": [42, 43, 44, 45], "LeftEyeBottom": [42, 47, 46, 45],
    "Nose": [27, 28, 29, 30, 31, 32, 33, 34, 35],
    "HighLipTop": [48, 49, 50, 51, 52, 53, 54], "HighLipBottom": [60, 61, 62, 63, 64],
    "LowLipTop": [60, 67, 66, 65, 64], "LowLipBottom": [48, 59, 58, 57, 56, 55, 54],
}


def dlib_features(image: np.ndarray) -> FaceFeatures:
    """The 68-point detection of the largest face mapped to our lines (needs dlib)."""
    import dlib
    import face_recognition_models

    faces = dlib.get_frontal_face_detector()(image, 1)
    if not faces:
        raise ShowFaceError("no face found in the benchmark image")
    face = max(faces, key=lambda r: r.width() * r.height())
    shape = dlib.shape_predictor(face_recognition_models.pose_predictor_model_location())(image, face)
    pts = np.array([[p.x, p.y] for p in shape.parts()], dtype=np.float64)
    lines = {n: FeatureLine(pts[idx]) for n, idx in DLIB_LINES.items()}
    h, w = image.shape[:2]
    return FaceFeatures(lines, {"Chin": pts[8]}, image="astronaut", size=(w, h))


def bench_features(image: np.ndarray) -> tuple[FaceFeatures, str]:
    try:
        return dlib_features(image), "dlib 68-point detection"
    except ImportError:
        pass
    from core.face.imm import load_asf
    from core.paths import shared_data

    asf = shared_data() / "imm_face_db" / "01-1m.asf"
    if not asf.exists():
        raise ShowFaceError("the fix benchmark needs dlib (pip install showface[detect]) or the "
                            f"IMM photos in {asf.parent}")
    f = load_asf(asf)
    pts = f.all_points()
    lo, hi = pts.min(0), pts.max(0)
    box_lo, box_hi = np.array([180.0, 60.0]), np.array([300.0, 200.0])  # the astronaut's face
    scale = float(np.min((box_hi - box_lo) / (hi - lo)))
    return f.transformed(lambda p: (p - lo) * scale + box_lo), "IMM 01-1 fitted to the face box"


def displacement_patterns(features: FaceFeatures) -> list[FaceFeatures]:
    """Five displacement fields on the features (same structure), in image pixels."""
    frame = face_frame(features)
    u = frame.iod

    def pattern(fn) -> FaceFeatures:
        out = features.copy()
        for name, line in out.lines.items():
            uv = frame.to_face(line.points)
            line.points = fn(name, uv) * u
        for name, p in out.points.items():
            out.points[name] = fn(name, frame.to_face(p[None]))[0] * u
        return out

    chin_v = float(frame.to_face(features.all_points())[:, 1].max())

    def arch(uv):  # 0 at a line's ends (shared corners stay shared), 1 in its middle
        return np.sin(np.pi * np.linspace(0, 1, len(uv)))

    def smile(name, uv):
        lip = "Lip" in name
        return np.stack([0.12 * uv[:, 0] * lip, -0.05 * np.abs(uv[:, 0]) * lip], 1)

    def open_mouth(name, uv):
        if name in ("LowLipTop", "LowLipBottom"):
            drop = 0.25 * arch(uv)
        elif name in ("Head", "Chin"):
            drop = 0.25 * np.clip((uv[:, 1] - 0.9) / max(chin_v - 0.9, 1e-6), 0, 1)
        else:
            drop = np.zeros(len(uv))
        return np.stack([np.zeros(len(uv)), drop], 1)

    def brows_up(name, uv):
        return np.stack([np.zeros(len(uv)), -0.08 * ("Brow" in name) * np.ones(len(uv))], 1)

    def blink(name, uv):
        return np.stack([np.zeros(len(uv)), 0.06 * ("EyeTop" in name) * arch(uv)], 1)

    def turn(name, uv):
        depth = np.clip(1 - (uv[:, 0] / 1.4) ** 2, 0, 1)  # the face's middle is nearer
        return np.stack([0.18 * depth, np.zeros(len(uv))], 1)

    return [pattern(f) for f in (smile, open_mouth, brows_up, blink, turn)]


def _mix(base: FaceFeatures, patterns: list[FaceFeatures], weights: np.ndarray) -> FaceFeatures:
    out = base.copy()
    for name, line in out.lines.items():
        line.points = line.points + sum(w * p.lines[name].points for w, p in zip(weights, patterns))
    for name in out.points:
        out.points[name] = out.points[name] + sum(w * p.points[name] for w, p in zip(weights, patterns))
    return out


def _paired(fix, remap, reps: int) -> dict:
    """fix() and remap() interleaved `reps` times (load from other processes falls on both
    alike): wall and process-CPU milliseconds of each call. CPU time is what the work costs,
    whatever else the machine runs; wall time is what a viewer waits."""
    out = {k: [] for k in ("fix", "remap", "fix_cpu", "remap_cpu")}
    for k in range(reps):
        for name, fn in (("fix", lambda: fix(k)), ("remap", remap)):
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            out[name].append((time.perf_counter() - t0) * 1e3)
            out[name + "_cpu"].append((time.process_time() - c0) * 1e3)
    return {k: np.array(v) for k, v in out.items()}


def _against_remap(warper: FixWarper, image: np.ndarray, targets: list) -> dict:
    """A FIX frame per target against a bare cv2.remap of the same image by the last target's
    full map, paired frame by frame (ms, ratios, and the share of the image FIX remaps)."""
    mx, my = warper.backward_map(targets[-1])
    full_map = np.ascontiguousarray(np.stack([mx, my], -1))

    def remap():
        return cv2.remap(image, full_map, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    remap()
    t = _paired(lambda k: warper.warp(targets[k]), remap, len(targets))
    fix, bare = np.array(t["fix"]), np.array(t["remap"])
    # the warp remaps only the box where the field can move pixels; its share of the image
    y0, y1, x0, x1 = warper._region_maps(targets[-1])[1]
    return {"fix_frame_ms": float(np.median(fix)), "bare_remap_ms": float(np.median(bare)),
            # each frame against the remap right after it: robust to other processes' load
            "fix_over_remap_median": float(np.median(fix / bare)),
            "fix_over_remap_best": float(fix.min() / bare.min()),
            "fix_over_remap_cpu": float(np.median(t["fix_cpu"])
                                        / max(np.median(t["remap_cpu"]), 1e-9)),
            "fix_remapped_share": (y1 - y0) * (x1 - x0) / float(image.shape[0] * image.shape[1])}


def _median_ms(fn, reps: int) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(times))


def run(quick: bool = False) -> dict:
    image = data.astronaut()  # 512×512 RGB, public domain (NASA)
    h, w = image.shape[:2]
    features, source = bench_features(image)
    patterns = displacement_patterns(features)
    rng = np.random.default_rng(7)
    reps = 10 if quick else 100
    mixes = [_mix(features, patterns, rng.uniform(0, 1, len(patterns))) for _ in range(reps)]

    t0 = time.perf_counter()
    warper = FixWarper(image, features)
    precompute_ms = (time.perf_counter() - t0) * 1e3
    warper.warp(mixes[0])  # warm-up (OpenCV's first call allocates)

    vs = _against_remap(warper, image, mixes)
    fix_ms = vs["fix_frame_ms"]
    it = iter(range(10 ** 9))

    # piecewise affine on the same points (image corners and edge midpoints pinned)
    edge = np.array([[0, 0], [w - 1, 0], [0, h - 1], [w - 1, h - 1], [w / 2, 0], [w / 2, h - 1],
                     [0, h / 2], [w - 1, h / 2]], dtype=np.float64)
    src = np.concatenate([features.all_points(), edge])

    def piecewise(target: FaceFeatures):
        dst = np.concatenate([target_points(features, target), edge])
        # skimage warps with the inverse map: output -> input
        if hasattr(PiecewiseAffineTransform, "from_estimate"):
            tform = PiecewiseAffineTransform.from_estimate(dst, src)
        else:
            tform = PiecewiseAffineTransform()
            tform.estimate(dst, src)
        return sk_warp(image, tform, output_shape=(h, w), order=1, preserve_range=True)

    pa_reps = 1 if quick else 5
    pa_ms = _median_ms(lambda: piecewise(mixes[next(it) % reps]), pa_reps)

    # accuracy of the frames: where the target feature points sample the base image
    errs = []
    for target in mixes[: min(reps, 10)]:
        bx, by = warper.backward_map(target)
        q = target_points(features, target).astype(np.float32)
        sx = cv2.remap(bx, q[None, :, 0], q[None, :, 1], cv2.INTER_LINEAR)[0]
        sy = cv2.remap(by, q[None, :, 0], q[None, :, 1], cv2.INTER_LINEAR)[0]
        p = features.all_points()
        errs.append(np.hypot(sx - p[:, 0], sy - p[:, 1]))
    errs = np.concatenate(errs)
    result = {
        "image": "skimage.data.astronaut 512x512",
        "features": source,
        "feature_points": int(len(features.all_points())),
        "grid_step": warper.grid_step,
        "frames": reps,
        "precompute_ms": round(precompute_ms, 2),
        "fix_frame_ms": round(fix_ms, 3),
        "bare_remap_ms": round(vs["bare_remap_ms"], 3),
        "piecewise_affine_ms": round(pa_ms, 2),
        # best: the fastest of each (what the work costs on an idle machine); median: frame by
        # frame against the remap next to it (what it costs here and now, under others' load)
        "fix_over_remap_best": round(vs["fix_over_remap_best"], 2),
        "fix_over_remap_median": round(vs["fix_over_remap_median"], 2),
        "piecewise_affine_over_fix": round(pa_ms / fix_ms, 1),
        "fix_over_remap_cpu": round(vs["fix_over_remap_cpu"], 2),
        "goal_fix_within_3x_remap": bool(vs["fix_over_remap_best"] <= 3),
        "fix_remapped_share": round(vs["fix_remapped_share"], 3),
        "load_average_1min": round(os.getloadavg()[0], 2),
        "cpus": os.cpu_count(),
        "landing_error_px_mean": round(float(errs.mean()), 3),
        "landing_error_px_p95": round(float(np.percentile(errs, 95)), 3),
    }
    result.update(whole_photo_ratio(reps))
    result.update(compare_generators(quick))
    return result


def whole_photo_ratio(reps: int) -> dict:
    """FIX against a bare remap on an IMM photo (640×480) whose face fills it, so that the
    warp's box is the whole image: the ratio without the gain of remapping only the face.
    A learned smile and turn at random amounts, paired frame by frame. Empty without IMM."""
    from core.face import ftf as ftf_mod
    from core.face.imm import imm_path, load_asf, subjects
    from core.paths import shared_data

    folder = shared_data() / "imm_face_db"
    people = subjects(folder) if folder.is_dir() else []
    if len(people) < 3:
        return {}
    base_id, models = people[0], people[1:3]
    base = load_asf(imm_path(folder, base_id, 1))
    img = _imm_photo(imm_path(folder, base_id, 1))
    learned = [ftf_mod.learn([(load_asf(imm_path(folder, m, 1)), load_asf(imm_path(folder, m, k)))
                              for m in models], key) for k, key in ((2, "smile"), (3, "turn"))]
    rng = np.random.default_rng(11)
    targets = [ftf_mod.apply_mix(base, [(f, float(a)) for f, a in zip(learned, rng.uniform(0, 1, 2))])
               for _ in range(reps)]
    warper = FixWarper(img, base)
    warper.warp(targets[0])
    vs = _against_remap(warper, img, targets)
    return {"imm_" + k: round(v, 3 if k.endswith(("_ms", "share")) else 2) for k, v in vs.items()}

def _imm_photo(path):
    bgr = cv2.imread(str(path.with_suffix(".jpg")), cv2.IMREAD_COLOR)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def compare_generators(quick: bool = False) -> dict:
    """FIX against the optical-flow morph on IMM smiles: both learned on model people, applied
    to other people's neutral photos, scored by SSIM around the mouth against each person's real
    smile (moved into the neutral photo's head position). Empty when the photos are absent."""
    from skimage.metrics import structural_similarity

    from core.face import ftf as ftf_mod
    from core.face.align import rigid_motion
    from core.face.imm import imm_path, load_asf, subjects
    from core.face.morph import FlowMorph
    from core.paths import shared_data

    folder = shared_data() / "imm_face_db"
    if not folder.is_dir():
        return {}
    people = subjects(folder)
    if len(people) < 4:
        return {}
    model, others = people[0], people[1:]
    bases = others[:1] if quick else others[:6]
    many = [p for p in others if p not in bases][: 3 if quick else 12]
    feats = {(p, k): load_asf(imm_path(folder, p, k)) for p in set(people) for k in (1, 2)}
    one = ftf_mod.learn([(feats[model, 1], feats[model, 2])], "smile")
    avg = ftf_mod.learn([(feats[p, 1], feats[p, 2]) for p in [model] + many], "smile")
    m_src = _imm_photo(imm_path(folder, model, 1))
    morph = FlowMorph.learn(m_src, _imm_photo(imm_path(folder, model, 2)),
                            feats[model, 1], feats[model, 2])
    scores: dict[str, list[float]] = {"unchanged": [], "morph": [], "fix_one_model": [],
                                      "fix_models": []}
    times = {"morph": [], "fix": []}
    for b in bases:
        img, fb = _imm_photo(imm_path(folder, b, 1)), feats[b, 1]
        real = _imm_photo(imm_path(folder, b, 2))
        back = rigid_motion(fb, feats[b, 2]).inverse()  # smile photo -> neutral head position
        M = np.hstack([back.matrix, [[back.tx], [back.ty]]])
        real = cv2.warpAffine(real, M, (img.shape[1], img.shape[0]), flags=cv2.INTER_LINEAR)
        lips = np.concatenate([fb.lines[n].points for n in ("HighLipTop", "LowLipBottom")])
        lo, hi = lips.min(0), lips.max(0)
        pad = 0.4 * (hi[0] - lo[0])
        box = (slice(int(lo[1] - pad), int(hi[1] + pad)), slice(int(lo[0] - pad), int(hi[0] + pad)))
        gray = lambda a: cv2.cvtColor(a, cv2.COLOR_RGB2GRAY)[box]
        score = lambda a: float(structural_similarity(gray(a), gray(real), data_range=255))
        morphed = morph.apply(img, fb, 1.0)
        times["morph"].append(_median_ms(lambda: morph.apply(img, fb, 1.0), 3))
        warper = FixWarper(img, fb)
        target = ftf_mod.apply(one, fb)
        fixed_one = warper.warp(target)
        times["fix"].append(_median_ms(lambda: warper.warp(target), 5))
        scores["unchanged"].append(score(img))
        scores["morph"].append(score(morphed))
        scores["fix_one_model"].append(score(fixed_one))
        scores["fix_models"].append(score(warper.warp(ftf_mod.apply(avg, fb))))
    out = {f"smile_mouth_ssim_{k}": round(float(np.mean(v)), 4) for k, v in scores.items()}
    out["smile_compared_on_people"] = len(bases)
    out["smile_fix_models"] = 1 + len(many)
    out["morph_frame_ms"] = round(float(np.median(times["morph"])), 2)
    out["fix_frame_ms_imm"] = round(float(np.median(times["fix"])), 2)  # 640×480
    return out

"""Feature Translation Functions (thesis §4.3.3-4.4): T = (F, M), source features and mapping
vectors, learned from model photos and applied to a base face.

Everything inside an FTF is in the face frame of `core.face.align` (eye midpoint origin, eye line
horizontal, inter-ocular distance 1): that is the thesis's normalization (size and 2-D rotation),
done once when learning so an FTF applies to any base face.

Learning (one or many model people): for each (source, destination) pair the model's rigid head
motion is removed (Procrustes on the eye corners and nose ends), both are put in the source's
face frame, the destination is resampled onto the source's points by the piecewise-proportional
rule (eq. 4.8-4.9) and M = F_d - F_s. Symmetric actions (everything but head moves) are averaged
with their mirror image; a head turn can take the same models' opposite turn, mirrored, as more
samples. Several people are put onto one reference source (the first pair's), each person's
vectors scaled to the median person's proportions, and combined per point by a robust average
(a 20%-trimmed mean by default), so one person's quirks and marking noise cancel.

Applying (eq. 4.10): F_n = F_b + a·M, with M looked up at F_b's points by the same
correspondence, scaled to the base's proportions (by default: vertical components by how far
below the eyes the mouth sits) and turned back into the base's pixels.
Amount 0 returns F_b unchanged, bit for bit. Mixes (eq. 4.11) add the displacements; a head turn
on top of a mix goes through the perspective calibration function (eq. 4.12).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core.atomic import write_text_atomic
from core import jsonfile
from core.errors import ShowFaceError
from core.face.align import face_frame, mirrored, remove_rigid_motion, swap_side
from core.face.features import FaceFeatures, FeatureLine
from core.face.lip_prior import ONE_PERSON_KEEP, damp_lip_shape
from core.face.segments import corresponding_positions, sample_at

# Feature groups whose mapping vectors scale with the size of the feature ("feature" scaling).
GROUPS: dict[str, tuple[str, ...]] = {
    "lips": ("HighLipTop", "HighLipBottom", "LowLipTop", "LowLipBottom"),
    "LeftEye": ("LeftEyeTop", "LeftEyeBottom"), "RightEye": ("RightEyeTop", "RightEyeBottom"),
    "LeftBrow": ("LeftBrowTop", "LeftBrowBottom"), "RightBrow": ("RightBrowTop", "RightBrowBottom"),
    "Nose": ("Nose",),
}
_GROUP_OF = {line: g for g, lines in GROUPS.items() for line in lines}
SCALINGS = ("none", "feature", "face", "proportions")


def _width(f: FaceFeatures, lines: tuple[str, ...]) -> float | None:
    pts = [f.lines[n].points for n in lines if n in f.lines]
    if not pts:
        return None
    x = np.concatenate(pts)[:, 0]
    return float(x.max() - x.min())


def feature_sizes(f: FaceFeatures) -> dict[str, float]:
    """Widths of each feature group and of the face (Head), in f's units."""
    out = {g: w for g, lines in GROUPS.items() if (w := _width(f, lines))}
    if (w := _width(f, ("Head",))):
        out["face"] = w
    lips = [f.lines[n].points for n in GROUPS["lips"] if n in f.lines]
    if lips:  # how far the mouth sits below the eye line (the face frame's y is 0 there)
        out["mouth_drop"] = float(np.concatenate(lips)[:, 1].mean())
    return out


@dataclass
class FTF:
    """One transformation between two model states, in the face frame."""

    state: str                      # the destination state: "expr:smile", "viseme:A", "head:yaw+30"
    source: FaceFeatures            # the model's source features (face frame)
    mapping: FaceFeatures           # same lines and points as source, holding vectors M
    from_state: str = "neutral"
    models: list[str] = field(default_factory=list)
    scaling: str = "proportions"    # how vectors follow the base's size (see SCALINGS)
    sizes: dict[str, float] = field(default_factory=dict)  # source feature sizes (face frame)

    def destination(self) -> FaceFeatures:
        """F_s + M: the model's destination features (face frame)."""
        out = self.source.copy()
        for n, line in out.lines.items():
            line.points = line.points + self.mapping.lines[n].points
        for n in out.points:
            out.points[n] = out.points[n] + self.mapping.points[n]
        return out


# --- correspondence ---------------------------------------------------------------------------
def resample_onto(ref: FaceFeatures, other: FaceFeatures, values: FaceFeatures) -> FaceFeatures:
    """`values` (structured like `other`) looked up at each point of `ref` by eq. 4.8-4.9.
    Only lines and points both have are kept."""
    out = FaceFeatures(image=ref.image, size=ref.size)
    for n, line in ref.lines.items():
        if n in other.lines and n in values.lines:
            pos = corresponding_positions(line, other.lines[n])
            out.lines[n] = FeatureLine(sample_at(values.lines[n].points, pos), list(line.control))
    for n in ref.points:
        if n in other.points and n in values.points:
            out.points[n] = values.points[n].copy()
    return out


def _difference(a: FaceFeatures, b: FaceFeatures) -> FaceFeatures:
    """a - b, line by line (same structure)."""
    return FaceFeatures({n: FeatureLine(a.lines[n].points - b.lines[n].points, list(b.lines[n].control))
                         for n in b.lines if n in a.lines},
                        {n: a.points[n] - b.points[n] for n in b.points if n in a.points})


# --- learning ---------------------------------------------------------------------------------
def learn_pair(src: FaceFeatures, dst: FaceFeatures, state: str, *, from_state: str = "neutral",
               rigid: str | None = "similarity", scaling: str = "proportions",
               model: str | None = None) -> FTF:
    """The FTF of one model person from its source to its destination photo."""
    if scaling not in SCALINGS:
        raise ShowFaceError(f"unknown FTF scaling {scaling!r}; use one of {', '.join(SCALINGS)}")
    if rigid:
        dst = remove_rigid_motion(src, dst, rigid)
    frame = face_frame(src)
    s_n, d_n = src.transformed(frame.apply), dst.transformed(frame.apply)
    d_on_s = resample_onto(s_n, d_n, d_n)
    common = FaceFeatures({n: s_n.lines[n] for n in d_on_s.lines},
                          {n: s_n.points[n] for n in d_on_s.points}, src.image, None)
    return FTF(state, common, _difference(d_on_s, common), from_state,
               [model or src.image or "model"], scaling, feature_sizes(common))


def mirror_ftf(ftf: FTF) -> FTF:
    """The FTF of the mirror-image action (a turn to the other side, a lopsided smile's twin):
    source and vectors reflected in the face frame, Left/Right swapped."""
    m = mirrored(ftf.mapping)  # vectors flip like points about x = 0
    return FTF(ftf.state, mirrored(ftf.source), m, ftf.from_state, list(ftf.models),
               ftf.scaling, {swap_side(k): v for k, v in ftf.sizes.items()})


def symmetrized(ftf: FTF) -> FTF:
    """The mean of an FTF and its mirror image: for actions that are symmetric by nature
    (expressions, visemes) this halves a model's lopsidedness and its marking noise."""
    twin = mirror_ftf(ftf)
    twin_on = resample_onto(ftf.source, twin.source, twin.mapping)
    mapping = ftf.mapping.copy()
    for n, line in mapping.lines.items():
        if n in twin_on.lines:
            line.points = (line.points + twin_on.lines[n].points) / 2
    for n in mapping.points:
        if n in twin_on.points:
            mapping.points[n] = (mapping.points[n] + twin_on.points[n]) / 2
    return FTF(ftf.state, ftf.source, mapping, ftf.from_state, list(ftf.models), ftf.scaling,
               dict(ftf.sizes))


def _scale_factors(ftf_sizes: dict[str, float], base_sizes: dict[str, float], scaling: str,
                   name: str) -> np.ndarray:
    """(sx, sy) multiplying the vectors of line `name` learned at ftf_sizes, for base_sizes."""
    def ratio(key: str) -> float:
        a, b = ftf_sizes.get(key), base_sizes.get(key)
        return b / a if a and b else 1.0
    if scaling == "proportions":  # a longer face moves further up and down
        return np.array([1.0, ratio("mouth_drop")])
    if scaling == "feature" and name in _GROUP_OF:
        r = ratio(_GROUP_OF[name])
        return np.array([r, r])
    if scaling in ("feature", "face"):
        return np.array([ratio("face"), 1.0])  # a wider face moves further sideways
    return np.ones(2)


def _robust_mean(stack: np.ndarray, combine: str) -> np.ndarray:
    if combine == "mean" or len(stack) < 3:
        return stack.mean(axis=0)
    if combine == "median":
        return np.median(stack, axis=0)
    if combine == "trimmed":  # drop the outer 20% each side
        k = int(0.2 * len(stack))
        s = np.sort(stack, axis=0)
        return s[k:len(stack) - k].mean(axis=0)
    raise ShowFaceError(f"unknown combination {combine!r}; use mean, median or trimmed")


def learn(pairs: list[tuple[FaceFeatures, FaceFeatures]], state: str, *,
          from_state: str = "neutral", rigid: str | None = "similarity",
          scaling: str = "proportions", combine: str = "trimmed",
          models: list[str] | None = None, symmetric: bool | None = None,
          mirrored_pairs: list[tuple[FaceFeatures, FaceFeatures]] | None = None,
          lip_shape: float | None = None) -> FTF:
    """One FTF from one or many (source, destination) pairs, one pair per model person.

    scaling: how vectors follow the base's size beyond the face frame's IOD normalization
    ("proportions": vertical components by how far below the eyes the mouth sits; "feature":
    each feature by its width; "face": sideways components by the face's width; "none").
    combine: "trimmed" (mean without the outer 20% each side), "median" or "mean".
    symmetric (default: on except for head movements) averages each person's FTF with its
    mirror image. mirrored_pairs are pairs of the mirror-image action (for "head:yaw+30", the
    same models turning the other way): their mirrored FTFs join the combination as more samples.
    lip_shape: the fraction of the lips' own shape change and parting kept
    (core.face.lip_prior); default 0.5 for an expression learned from one model person (pairs
    whose `models` names are all the same, e.g. two neutral photos of one person), else 1.
    """
    if not pairs:
        raise ShowFaceError("learning an FTF needs at least one (source, destination) pair")
    names = models or [s.image or f"model{i + 1}" for i, (s, _) in enumerate(pairs)]
    if symmetric is None:
        symmetric = not state.startswith("head:")
    singles = [learn_pair(s, d, state, from_state=from_state, rigid=rigid, scaling=scaling,
                          model=m) for (s, d), m in zip(pairs, names)]
    singles += [mirror_ftf(learn_pair(s, d, state, from_state=from_state, rigid=rigid,
                                      scaling=scaling, model=f"mirror:{s.image or i + 1}"))
                for i, (s, d) in enumerate(mirrored_pairs or [])]
    if symmetric:
        singles = [symmetrized(f) for f in singles]
    if lip_shape is None:
        one_person = len(set(names)) == 1 and not mirrored_pairs
        lip_shape = ONE_PERSON_KEEP if one_person and state.startswith("expr:") else 1.0
    out = singles[0] if len(singles) == 1 else _combine(singles, state, from_state, scaling,
                                                        combine)
    if lip_shape < 1.0:
        out.mapping = damp_lip_shape(out.source, out.mapping, lip_shape)
    return out


def _combine(singles: list[FTF], state: str, from_state: str, scaling: str,
             combine: str) -> FTF:
    """Several people's FTFs on one reference source, each scaled to the median person's
    proportions, combined per point by a robust average."""
    ref = singles[0]
    # the averaged vectors are those of a person of median feature sizes
    sizes = {k: float(np.median([f.sizes[k] for f in singles if k in f.sizes]))
             for k in ref.sizes}
    # reference source: the mean of all sources on the first one's points
    srcs = [resample_onto(ref.source, f.source, f.source) for f in singles]
    maps = []
    for f in singles:
        m = resample_onto(ref.source, f.source, f.mapping)
        for n, line in m.lines.items():
            line.points = line.points * _scale_factors(f.sizes, sizes, scaling, n)
        for n in m.points:
            m.points[n] = m.points[n] * _scale_factors(f.sizes, sizes, scaling, n)
        maps.append(m)
    lines = [n for n in ref.source.lines if all(n in m.lines for m in maps)]
    points = [n for n in ref.source.points if all(n in m.points for m in maps)]
    source = FaceFeatures(
        {n: FeatureLine(np.mean([s.lines[n].points for s in srcs], axis=0),
                        list(ref.source.lines[n].control)) for n in lines},
        {n: np.mean([s.points[n] for s in srcs], axis=0) for n in points})
    mapping = FaceFeatures(
        {n: FeatureLine(_robust_mean(np.stack([m.lines[n].points for m in maps]), combine),
                        list(ref.source.lines[n].control)) for n in lines},
        {n: _robust_mean(np.stack([m.points[n] for m in maps]), combine) for n in points})
    models = list(dict.fromkeys(m for f in singles for m in f.models))  # a person once
    return FTF(state, source, mapping, from_state, models, scaling, sizes)


# --- applying ---------------------------------------------------------------------------------
def displacement(ftf: FTF, base: FaceFeatures) -> FaceFeatures:
    """M normalized to the base (eq. 4.10's M_sd): vectors in base pixels at each base point.
    Lines or points the FTF does not have get zero vectors."""
    frame = face_frame(base)
    back = frame.inverse()
    b_n = base.transformed(frame.apply)
    base_sizes = feature_sizes(b_n)
    m = resample_onto(b_n, ftf.source, ftf.mapping)
    out = FaceFeatures(image=base.image, size=base.size)
    for n, line in base.lines.items():
        if n in m.lines:
            v = m.lines[n].points * _scale_factors(ftf.sizes, base_sizes, ftf.scaling, n)
            out.lines[n] = FeatureLine(back.apply_vectors(v), list(line.control))
        else:
            out.lines[n] = FeatureLine(np.zeros_like(line.points), list(line.control))
    for n, p in base.points.items():
        if n in m.points:
            v = m.points[n] * _scale_factors(ftf.sizes, base_sizes, ftf.scaling, n)
            out.points[n] = back.apply_vectors(v[None])[0]
        else:
            out.points[n] = np.zeros(2)
    return out


def _add(base: FaceFeatures, terms: list[tuple[float, FaceFeatures]]) -> FaceFeatures:
    out = base.copy()
    for a, d in terms:
        if a == 0:
            continue  # exactly nothing, not a rounding of nothing
        for n, line in out.lines.items():
            line.points = line.points + a * d.lines[n].points
        for n in out.points:
            out.points[n] = out.points[n] + a * d.points[n]
    return out


def apply(ftf: FTF, base: FaceFeatures, amount: float = 1.0) -> FaceFeatures:
    """F_n = F_b + a·M (eq. 4.10), in the base's pixels."""
    if amount == 0:
        return base.copy()
    return _add(base, [(amount, displacement(ftf, base))])


def apply_mix(base: FaceFeatures, terms: list[tuple[FTF, float]],
              head: tuple[FTF, float] | None = None) -> FaceFeatures:
    """A mix of FTFs on the base: talking and expressions add linearly (eq. 4.11); a head move
    on top is first calibrated to the mix by `calibrate` (eq. 4.12)."""
    out = _add(base, [(a, displacement(f, base)) for f, a in terms if a != 0])
    if head is not None and head[1] != 0:
        turn = calibrate(head[0], terms) if any(a != 0 for _, a in terms) else head[0]
        out = _add(out, [(head[1], displacement(turn, out))])
    return out


def calibrate(head: FTF, terms: list[tuple[FTF, float]]) -> FTF:
    """The perspective calibration function f_p (eq. 4.12): move the head FTF's source and
    destination model features by the mix, and learn the FTF between the moved pair."""
    src = apply_mix(head.source, terms)
    dst = apply_mix(head.destination(), terms)
    out = learn_pair(src, dst, head.state, from_state=head.from_state, rigid=None,
                     scaling=head.scaling)
    out.models = list(head.models)
    return out


# --- files: one JSON file per FTF, a folder of them is a library -----------------------------
# The one implementation of the FTF file: core.character.ftf_library (a character's library, with
# its optional "derived" note) and core.project.ftf_store (a project's) call these.
FORMAT = "showface.ftf/1"


def _exact(features: FaceFeatures) -> dict:
    """Features as JSON with 6 decimals (face-frame units are small numbers)."""
    data = features.to_dict()
    data["lines"] = {n: {"points": np.round(l.points, 6).tolist(), "control": list(l.control)}
                     for n, l in features.lines.items()}
    data["points"] = {n: np.round(p, 6).tolist() for n, p in features.points.items()}
    return data


def key_of(ftf: FTF) -> str:
    """The library key: the state, or "from->to" for a transition that does not start neutral."""
    return ftf.state if ftf.from_state == "neutral" else f"{ftf.from_state}->{ftf.state}"


def to_dict(ftf: FTF) -> dict:
    return {"format": FORMAT, "state": ftf.state, "from_state": ftf.from_state,
            "models": list(ftf.models), "scaling": ftf.scaling,
            "sizes": {k: round(float(v), 6) for k, v in ftf.sizes.items()},
            "source": _exact(ftf.source), "mapping": _exact(ftf.mapping)}


def from_dict(data: dict, source: str | Path | None = None) -> FTF:
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ShowFaceError(f"not an FTF file: expected \"format\": \"{FORMAT}\"", file=source)
    try:
        src = FaceFeatures.from_dict(data["source"], source)
        mapping = FaceFeatures.from_dict(data["mapping"], source)
        scaling = str(data.get("scaling", "proportions"))
        ftf = FTF(str(data["state"]), src, mapping, str(data.get("from_state", "neutral")),
                  [str(m) for m in data.get("models", [])], scaling,
                  {str(k): float(v) for k, v in (data.get("sizes") or {}).items()})
    except (KeyError, TypeError, ValueError) as exc:
        raise ShowFaceError(f"malformed FTF: missing or wrong field ({exc})", file=source) from None
    if scaling not in SCALINGS:
        raise ShowFaceError(f"unknown scaling {scaling!r}; use one of {', '.join(SCALINGS)}",
                            file=source)
    bad = [n for n in src.lines if n not in mapping.lines
           or mapping.lines[n].points.shape != src.lines[n].points.shape]
    bad += [n for n in src.points if n not in mapping.points]
    if bad:
        raise ShowFaceError(f"mapping does not match the source features at {', '.join(bad)}",
                            file=source, hint="every source line needs one vector per point")
    return ftf


def write_dict(data: dict, path: str | Path) -> None:
    """Save `to_dict`'s dict (with any fields a caller added after it) as the file's bytes:
    compact JSON and a newline, atomically."""
    write_text_atomic(path, json.dumps(data, separators=(",", ":")) + "\n")


def save(ftf: FTF, path: str | Path) -> None:
    write_dict(to_dict(ftf), path)


def read_json(path: str | Path):
    """The parsed JSON of an FTF file (any value: callers may skip files that are not FTFs)."""
    return jsonfile.read_json(path, "FTF file")


def load(path: str | Path) -> FTF:
    return from_dict(read_json(path), Path(path))


def file_name(key: str) -> str:
    """"expr:smile" -> expr_smile.json, "head:yaw+30" -> head_yawp30.json."""
    return (key.replace("->", "__").replace(":", "_").replace("+", "p").replace("-", "m")
            + ".json")


class FtfLibrary:
    """A folder of FTF files, keyed by their state ("viseme:A", "expr:smile", "head:yaw+30");
    the key is read from each file, so file names are only a convention."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self._cache: dict[str, FTF] | None = None

    def _scan(self) -> dict[str, FTF]:
        if self._cache is None:
            self._cache = {}
            if self.folder.is_dir():
                for path in sorted(self.folder.glob("*.json")):
                    ftf = load(path)
                    self._cache[key_of(ftf)] = ftf
        return self._cache

    def keys(self) -> list[str]:
        return sorted(self._scan())

    def __contains__(self, key: str) -> bool:
        return key in self._scan()

    def __len__(self) -> int:
        return len(self._scan())

    def get(self, key: str) -> FTF:
        lib = self._scan()
        if key not in lib:
            raise ShowFaceError(f"no FTF for {key!r} in the library", file=self.folder,
                                hint=f"known: {', '.join(sorted(lib)) or 'none'}")
        return lib[key]

    __getitem__ = get

    def add(self, ftf: FTF) -> Path:
        """Save (replacing the FTF of the same key) and return the file written."""
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / file_name(key_of(ftf))
        save(ftf, path)
        if self._cache is not None:
            self._cache[key_of(ftf)] = ftf
        return path

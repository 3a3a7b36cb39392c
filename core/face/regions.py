"""Facial regions (thesis §4.5.1): feature islands, face patches and newly appeared areas.

Everything is derived from whatever lines a `FaceFeatures` has; a missing line only removes the
region or the patch feature that needs it. Patches are laid out in a face frame (origin between
the eyes, x along the eye axis, unit = inter-ocular distance) so a tilted head keeps its patches.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures

# Table 4-3 (forehead and jaw patches, as printed) and our own rows for the rest of the face.
# Names are feature lines, feature points, or Head rays: HeadTop/HeadBottom/HeadLeft/HeadRight
# are the Head points straight above/below/towards the subject's left/right of the patch point
# (the thesis's four points for a closed line). "Left" is the subject's left (image right).
PATCH_FEATURES: dict[str, tuple[str, ...]] = {
    "RightForehead": ("HeadTop", "HeadRight", "Hair", "RightBrowTop", "RightForehead"),
    "CentreForehead": ("HeadTop", "HeadRight", "HeadLeft", "Hair", "RightBrowTop", "LeftBrowTop",
                       "RightForehead", "LeftForehead"),
    "LeftForehead": ("HeadTop", "HeadLeft", "Hair", "LeftBrowTop", "LeftForehead"),
    "RightEye": ("RightBrowTop", "RightBrowBottom", "RightEyeTop", "RightEyeBottom", "HeadRight",
                 "Head", "Nose", "RightEar"),
    "LeftEye": ("LeftBrowTop", "LeftBrowBottom", "LeftEyeTop", "LeftEyeBottom", "HeadLeft",
                "Head", "Nose", "LeftEar"),
    "Nose": ("Nose", "RightEyeTop", "RightEyeBottom", "LeftEyeTop", "LeftEyeBottom",
             "RightBrowTop", "RightBrowBottom", "LeftBrowTop", "LeftBrowBottom", "HighLipTop"),
    "RightCheek": ("RightEyeBottom", "Nose", "HighLipTop", "LowLipBottom", "HeadRight", "Head",
                   "RightCheek", "RightEar"),
    "LeftCheek": ("LeftEyeBottom", "Nose", "HighLipTop", "LowLipBottom", "HeadLeft", "Head",
                  "LeftCheek", "LeftEar"),
    "UpperLip": ("Nose", "HighLipTop", "RightCheek", "LeftCheek"),
    "RightJaw": ("HeadBottom", "HeadRight", "Head", "LowLipBottom", "HighLipTop", "Chin",
                 "RightCheek"),
    "CentreJaw": ("HeadBottom", "HeadLeft", "HeadRight", "Head", "LowLipBottom", "Chin"),
    "LeftJaw": ("HeadBottom", "HeadLeft", "Head", "LowLipBottom", "HighLipTop", "Chin",
                "LeftCheek"),
}
PATCH_NAMES: tuple[str, ...] = tuple(PATCH_FEATURES)
HEAD_RAYS = {"HeadTop": (0, -1), "HeadBottom": (0, 1), "HeadLeft": (1, 0), "HeadRight": (-1, 0)}

# Feature islands: (name, line above, line below). Lips use the inner lines when they exist.
_ISLANDS = (
    ("RightBrow", "RightBrowTop", "RightBrowBottom"), ("LeftBrow", "LeftBrowTop", "LeftBrowBottom"),
    ("RightEye", "RightEyeTop", "RightEyeBottom"), ("LeftEye", "LeftEyeTop", "LeftEyeBottom"),
    ("UpperLip", "HighLipTop", "HighLipBottom"), ("Mouth", "HighLipBottom", "LowLipTop"),
    ("LowerLip", "LowLipTop", "LowLipBottom"),
)
# A closed-lips mouth is this tall (outer lines) per unit of mouth width; more means an opening.
CLOSED_LIPS_HEIGHT = 0.30


@dataclass(frozen=True)
class Island:
    name: str
    upper: str
    lower: str


def islands(features: FaceFeatures) -> list[Island]:
    """The feature islands this feature set defines (both bounding lines present)."""
    have = features.lines
    out = [Island(n, u, l) for n, u, l in _ISLANDS if u in have and l in have]
    if "HighLipTop" in have and "LowLipBottom" in have and not any(
            i.name in ("UpperLip", "Mouth", "LowerLip") for i in out):
        out.append(Island("Lips", "HighLipTop", "LowLipBottom"))  # outer lines only (IMM)
    return out


@dataclass(frozen=True)
class FaceFrame:
    """A similarity frame on the face: origin between the eyes, unit = inter-ocular distance."""

    origin: np.ndarray
    axis: np.ndarray  # unit vector from the subject's right eye to the left eye (image x+)
    iod: float

    def to_face(self, xy: np.ndarray) -> np.ndarray:
        d = (np.asarray(xy, dtype=np.float64) - self.origin) / self.iod
        perp = np.array([-self.axis[1], self.axis[0]])
        return np.stack([d @ self.axis, d @ perp], axis=-1)

    def to_image(self, uv: np.ndarray) -> np.ndarray:
        uv = np.asarray(uv, dtype=np.float64)
        perp = np.array([-self.axis[1], self.axis[0]])
        return self.origin + self.iod * (uv[..., :1] * self.axis + uv[..., 1:2] * perp)


def _centre(features: FaceFeatures, *names: str) -> np.ndarray | None:
    pts = [features.lines[n].points for n in names if n in features.lines]
    return np.concatenate(pts).mean(axis=0) if pts else None


def face_frame(features: FaceFeatures) -> FaceFrame:
    """The frame from the eyes, else the brows, else the spread of all points."""
    for right, left in ((("RightEyeTop", "RightEyeBottom"), ("LeftEyeTop", "LeftEyeBottom")),
                        (("RightBrowTop", "RightBrowBottom"), ("LeftBrowTop", "LeftBrowBottom"))):
        r, l = _centre(features, *right), _centre(features, *left)
        if r is not None and l is not None and np.linalg.norm(l - r) > 1e-6:
            dist = float(np.linalg.norm(l - r))
            axis = (l - r) / dist
            origin = (r + l) / 2
            if right[0].endswith("BrowTop"):  # brows sit wider apart than the eyes, and above
                dist /= 1.15
                origin = origin + 0.28 * dist * np.array([-axis[1], axis[0]])
            return FaceFrame(origin, axis, dist)
    pts = features.all_points()
    if len(pts) < 3:
        raise ShowFaceError("the features have too few points to find the face",
                            hint="mark at least the eyes, or the brows and the lips")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    iod = max(float(hi[0] - lo[0]) / 2.2, 1.0)
    return FaceFrame(np.array([(lo[0] + hi[0]) / 2, lo[1] + 0.45 * (hi[1] - lo[1])]),
                     np.array([1.0, 0.0]), iod)


@dataclass(frozen=True)
class FaceLevels:
    """Face-frame levels (v, down) and half-widths (u) that split the face into patches."""

    brow: float = -0.35
    brow_inner: float = 0.2
    eye_low: float = 0.2
    nose_low: float = 0.65
    nose_half: float = 0.22
    mouth_mid: float = 1.0
    mouth_low: float = 1.15
    mouth_half: float = 0.42


def face_levels(features: FaceFeatures, frame: FaceFrame) -> FaceLevels:
    """Measured levels where the lines exist, typical proportions where they do not."""
    lv = FaceLevels().__dict__.copy()
    uv = {n: frame.to_face(l.points) for n, l in features.lines.items()}
    brows = [uv[n] for n in ("RightBrowTop", "LeftBrowTop", "RightBrowBottom", "LeftBrowBottom")
             if n in uv]
    if brows:
        b = np.concatenate(brows)
        lv["brow"] = float(b[:, 1].mean())
        lv["brow_inner"] = float(np.clip(np.abs(b[:, 0]).min(), 0.05, 0.45))
    eyes = [uv[n] for n in ("RightEyeBottom", "LeftEyeBottom", "RightEyeTop", "LeftEyeTop") if n in uv]
    if eyes:
        lv["eye_low"] = float(np.concatenate(eyes)[:, 1].max()) + 0.1
    if "Nose" in uv:
        lv["nose_low"] = float(uv["Nose"][:, 1].max())
        lv["nose_half"] = float(np.clip(np.abs(uv["Nose"][:, 0]).max(), 0.1, 0.5))
    lips = [uv[n] for n in ("HighLipTop", "HighLipBottom", "LowLipTop", "LowLipBottom") if n in uv]
    if lips:
        m = np.concatenate(lips)
        lv["mouth_mid"] = float((m[:, 1].min() + m[:, 1].max()) / 2)
        lv["mouth_low"] = float(m[:, 1].max())
        lv["mouth_half"] = float(np.abs(m[:, 0]).max())
    lv["eye_low"] = min(lv["eye_low"], lv["nose_low"] - 0.05)
    return FaceLevels(**lv)


def patch_labels(features: FaceFeatures, xy: np.ndarray) -> np.ndarray:
    """Index into PATCH_NAMES of the face patch each image point (…, 2) falls in."""
    frame = face_frame(features)
    lv = face_levels(features, frame)
    uv = frame.to_face(xy)
    u, v = uv[..., 0], uv[..., 1]
    idx = {n: i for i, n in enumerate(PATCH_NAMES)}
    side = np.sign(u)  # + is the subject's left

    def sided(right: str, left: str) -> np.ndarray:
        return np.where(side > 0, idx[left], idx[right])

    label = np.where(np.abs(u) <= lv.brow_inner, idx["CentreForehead"],
                     sided("RightForehead", "LeftForehead"))
    band_eye = v >= lv.brow - 0.1
    label = np.where(band_eye, np.where(np.abs(u) <= lv.brow_inner, idx["Nose"],
                                        sided("RightEye", "LeftEye")), label)
    band_mid = v >= lv.eye_low
    mid = np.where(np.abs(u) <= lv.nose_half, idx["Nose"], sided("RightCheek", "LeftCheek"))
    below_nose = v >= lv.nose_low + 0.03
    mid = np.where(below_nose & (np.abs(u) <= lv.mouth_half), idx["UpperLip"], mid)
    label = np.where(band_mid, mid, label)
    band_low = v >= lv.mouth_mid
    low = np.where(np.abs(u) <= lv.mouth_half, idx["CentreJaw"],
                   np.where(v >= lv.mouth_low + 0.05, sided("RightJaw", "LeftJaw"),
                            sided("RightCheek", "LeftCheek")))
    return np.where(band_low, low, label)


# --- newly appeared areas: the mouth's inside ------------------------------------------------
def _line_at(points: np.ndarray, x: np.ndarray) -> np.ndarray:
    order = np.argsort(points[:, 0])
    return np.interp(x, points[order, 0], points[order, 1])


def mouth_width(features: FaceFeatures) -> float:
    pts = [features.lines[n].points for n in ("HighLipTop", "LowLipBottom", "HighLipBottom",
                                              "LowLipTop") if n in features.lines]
    if not pts:
        return 0.0
    p = np.concatenate(pts)
    return float(p[:, 0].max() - p[:, 0].min())


def mouth_interior(features: FaceFeatures, openness: float | None = None, samples: int = 24
                   ) -> np.ndarray | None:
    """The polygon (K, 2) of the mouth's open inside, or None when the mouth is closed/unknown.

    From the inner lip lines when they exist. Otherwise estimated from the outer lines: the part
    of the outer mouth taller than closed lips are (CLOSED_LIPS_HEIGHT × width), centred between
    them. `openness` (inner height / mouth width) overrides the measured opening.
    """
    L = features.lines
    if "HighLipBottom" in L and "LowLipTop" in L and openness is None:
        top, bottom = L["HighLipBottom"].points, L["LowLipTop"].points
    elif "HighLipTop" in L and "LowLipBottom" in L:
        top, bottom = L["HighLipTop"].points, L["LowLipBottom"].points
    else:
        return None
    lo = max(top[:, 0].min(), bottom[:, 0].min())
    hi = min(top[:, 0].max(), bottom[:, 0].max())
    if hi - lo < 2:
        return None
    x = np.linspace(lo, hi, samples)
    yt, yb = _line_at(top, x), _line_at(bottom, x)
    if not ("HighLipBottom" in L and "LowLipTop" in L) or openness is not None:
        width = hi - lo
        height = yb - yt
        closed = CLOSED_LIPS_HEIGHT * width
        # the lips' profile: tallest in the middle, nothing at the corners
        profile = np.sqrt(np.clip(1 - ((x - (lo + hi) / 2) / (width / 2)) ** 2, 0, 1))
        if openness is None:
            gap = np.clip(height.max() - closed, 0, None) * profile
        else:
            gap = max(float(openness), 0.0) * width * profile
        mid = (yt + yb) / 2
        yt, yb = mid - gap / 2, mid + gap / 2
    if float(np.max(yb - yt)) < 1.0:
        return None
    return np.concatenate([np.stack([x, yt], 1), np.stack([x[::-1], yb[::-1]], 1)])


# --- the weights of one grid node on its region's feature points (used by the warp) ----------
def line_segments(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segment endpoints and their vertex indices; a line whose ends meet is closed."""
    n = len(points)
    ia = np.arange(n - 1)
    step = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if n > 3 and np.linalg.norm(points[0] - points[-1]) < 1.5 * max(step.mean(), 1e-9):
        ia = np.arange(n)
    ib = (ia + 1) % n
    return ia, ib, step


def closest_on_line(nodes: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Soft closest point of a line for each node: (distance (n,), vertex weights (n, k)).

    Segments are weighted by exp(-(d - dmin)/tau) with tau growing with the distance: near the
    line this is the closest point; farther away it averages a neighbourhood (the thesis's
    smoothing), and it never jumps where two parts of the line are equally close.
    """
    ia, ib, _ = line_segments(points)
    a, b = points[ia], points[ib]
    ab = b - a
    len2 = np.maximum((ab ** 2).sum(1), 1e-12)
    rel = nodes[:, None, :] - a[None]
    t = np.clip((rel * ab[None]).sum(-1) / len2, 0.0, 1.0)
    dist = np.linalg.norm(rel - t[..., None] * ab[None], axis=-1)
    dmin = dist.min(axis=1)
    tau = 1.0 + 0.3 * dmin
    k = np.exp(-(dist - dmin[:, None]) / tau[:, None])
    k[k < 1e-3] = 0.0
    k /= k.sum(axis=1, keepdims=True)
    w = np.zeros((len(nodes), len(points)))
    np.add.at(w.T, ia, (k * (1 - t)).T)
    np.add.at(w.T, ib, (k * t).T)
    return dmin, w


def ray_hit(nodes: np.ndarray, points: np.ndarray, direction: tuple[int, int]
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nearest crossing of the line by a ray from each node: (distance, taper, weights).

    Distance is inf where the ray misses. An open line's crossings fade out near its ends
    (taper), so the weight does not jump where a ray starts to miss.
    """
    ia, ib, step = line_segments(points)
    a, b = points[ia], points[ib]
    ax = 0 if direction[0] == 0 else 1  # the coordinate the ray keeps fixed
    along = 1 - ax
    sign = direction[along]
    ca, cb = a[:, ax], b[:, ax]
    c = nodes[:, ax:ax + 1]
    den = cb - ca
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (c - ca[None]) / den[None]
    ok = (den[None] != 0) & (t >= 0) & (t <= 1)
    t = np.where(ok, t, 0.0)
    hit = a[None, :, along] + t * (b - a)[None, :, along]
    dist = (hit - nodes[:, along:along + 1]) * sign
    dist = np.where(ok & (dist >= 0), dist, np.inf)
    j = np.argmin(dist, axis=1)
    rows = np.arange(len(nodes))
    d = dist[rows, j]
    tj = np.nan_to_num(t[rows, j])
    w = np.zeros((len(nodes), len(points)))
    miss = ~np.isfinite(d)
    w[rows, ia[j]] += np.where(miss, 0, 1 - tj)
    w[rows, ib[j]] += np.where(miss, 0, tj)
    closed = len(ia) == len(points)
    if closed:
        taper = np.ones(len(nodes))
    else:
        arc = np.concatenate([[0.0], np.cumsum(step)])
        s = arc[ia[j]] + tj * step[ia[j]]
        total = max(arc[-1], 1e-9)
        taper = np.clip(np.minimum(s, total - s) / (0.12 * total), 0.0, 1.0)
    return d, np.where(miss, 0.0, taper), w


def island_weights(nodes: np.ndarray, upper: np.ndarray, lower: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 4.13 for nodes between two lines: (inside mask, upper weights, lower weights)."""
    def column(points):
        order = np.argsort(points[:, 0], kind="stable")
        xs = points[order, 0]
        y = np.interp(nodes[:, 0], xs, points[order, 1])
        pos = np.interp(nodes[:, 0], xs, np.arange(len(xs)))
        i0 = np.floor(pos).astype(int)
        i1 = np.minimum(i0 + 1, len(xs) - 1)
        f = pos - i0
        w = np.zeros((len(nodes), len(points)))
        rows = np.arange(len(nodes))
        np.add.at(w, (rows, order[i0]), 1 - f)
        np.add.at(w, (rows, order[i1]), f)
        return y, w, xs[0], xs[-1]

    yu, wu, u0, u1 = column(upper)
    yl, wl, l0, l1 = column(lower)
    x, y = nodes[:, 0], nodes[:, 1]
    inside = (x >= max(u0, l0)) & (x <= min(u1, l1)) & (y >= yu) & (y <= yl) & (yl - yu > 1e-6)
    f = np.where(inside, (y - yu) / np.maximum(yl - yu, 1e-6), 0.0)
    return inside, wu * (1 - f)[:, None], wl * f[:, None]


# --- consistent targets: inner features first -------------------------------------------------
# Which features give way when target points would cross (0 wins). An FTF learned on other
# people moves the outline (IMM's occluding contour, the estimated crown and hair line) by much
# more than the brows and eyes next to it: under a 30° turn the near-side contour runs 40 px out
# from a brow end 5 px away, the far-side one across it. No one-to-one warp meets both; the eyes
# and brows are what a viewer looks at, so the outline gives way.
_INNER = ("Eye", "Brow", "Nose", "Lip")


# Within one lip or brow, the line that is often estimated (IMM has no inner lips or lower brow
# lines) keeps to the one that is always marked, over a short reach (a lip's thickness).
FOLLOWS = {"HighLipBottom": "HighLipTop", "LowLipTop": "LowLipBottom",
           "RightBrowBottom": "RightBrowTop", "LeftBrowBottom": "LeftBrowTop"}
FOLLOW_REACH = 0.3  # IOD units


def feature_rank(name: str) -> int:
    if any(k in name for k in _INNER):
        return 0
    if name in ("Head", "LeftEar", "RightEar"):
        return 2
    if name == "Hair":
        return 3
    return 1  # the named (FDP) points


class TargetGuard:
    """Keeps nearby feature points of different rank (and a FOLLOWS line and its leader) from
    crossing: the lower-ranked point of each pair within `radius` (IOD units) moves so that
    the pair's relative displacement is at most `lipschitz` × their base distance + `slack`
    (projections, smoothed along its line). A displacement field with a Lipschitz constant
    below 1 is one-to-one, so the warp can meet the result. A target that already satisfies
    this is left exactly as it is: features land where sent."""

    def __init__(self, features: FaceFeatures, layout: dict[str, slice], radius: float = 0.8,
                 lipschitz: float = 0.75, slack: float = 0.5, rounds: int = 10,
                 spread: int = 6):
        pts = features.all_points()
        rank = np.zeros(len(pts), int)
        for name, sl in layout.items():
            rank[sl] = feature_rank(name)
        r = radius * face_frame(features).iod
        dist = np.linalg.norm(pts[None, :, :] - pts[:, None, :], axis=-1)
        pair = (rank[:, None] < rank[None, :]) & (dist < r)
        near = dist < FOLLOW_REACH * face_frame(features).iod
        for follower, leader in FOLLOWS.items():
            if follower in layout and leader in layout:
                pair[layout[leader], layout[follower]] |= near[layout[leader], layout[follower]]
        self.i, self.j = np.nonzero(pair)
        # slack (pixels): coincident points (the Chin on the Head line) may differ sub-pixel
        self.bound = lipschitz * dist[self.i, self.j] + slack
        self.rounds = rounds
        self.n = len(pts)
        # S smooths a correction along each line ([1 2 1]/4, closed lines wrap), a point's alone
        S = np.eye(self.n)
        for name, sl in layout.items():
            if name not in features.lines or sl.stop - sl.start < 3:
                continue
            k = sl.stop - sl.start
            idx = np.arange(sl.start, sl.stop)
            closed = len(line_segments(features.lines[name].points)[0]) == k
            prev = np.roll(idx, 1) if closed else np.concatenate([idx[:1], idx[:-1]])
            nxt = np.roll(idx, -1) if closed else np.concatenate([idx[1:], idx[-1:]])
            S[idx] = 0.0
            np.add.at(S, (idx, idx), 0.5)
            np.add.at(S, (idx, prev), 0.25)
            np.add.at(S, (idx, nxt), 0.25)
        # spread over a few points so the outline gives way as a whole, not with a notch
        self._smooth = np.linalg.matrix_power(S, spread)

    def __call__(self, d: np.ndarray) -> np.ndarray:
        """Displacements d (N, 2) of the base points, made consistent."""
        if len(self.i) == 0:
            return d
        d = np.array(d, dtype=np.float64)
        for k in range(self.rounds + 2):
            rel = d[self.j] - d[self.i]
            norm = np.linalg.norm(rel, axis=1)
            bad = norm > self.bound + 1e-6
            if not bad.any():
                break
            # the point j's displacement pulled onto the ball of radius bound around d_i
            want = d[self.i[bad]] + rel[bad] * (self.bound[bad] / norm[bad])[:, None]
            j = self.j[bad]
            delta = want - d[j]
            count = np.maximum(np.bincount(j, minlength=self.n), 1)
            step = np.stack([np.bincount(j, delta[:, 0], self.n),
                             np.bincount(j, delta[:, 1], self.n)], 1) / count[:, None]
            d = d + (self._smooth @ step if k < self.rounds else step)
        return d

"""The generic in-mouth fill against real open mouths: IMM free-expression photos (state 6) whose
mouth opens, and the person's neutral photo opened by FIX to those features. The fill's colour
(mean Lab of the opening's middle) and its luminance profile from the upper to the lower lip
come closer to the real photo's than a black inside does (the old near-black look), its edge
against the lips is about as soft as the real photos', and the lips' outer edges are untouched. On the demo (lips apart in the photo), the newly opened band
is a dark red-brown that ramps down from the teeth, not a black crescent."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.character import load_character
from core.face.align import remove_rigid_motion
from core.face.imm import imm_path, load_subject
from core.face.newareas import fill_mouth
from core.face.warp import FixWarper
from core.fml.state import FaceState
from core.render.generators import make_generator


def _photo(imm, subject, state):
    bgr = cv2.imread(str(imm_path(imm, subject, state).with_suffix(".jpg")))
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _lab(rgb):
    return cv2.cvtColor(rgb.astype(np.float32) / 255, cv2.COLOR_RGB2Lab)


def _line(f, name):
    p = f.lines[name].points
    return p[np.argsort(p[:, 0])]


def _columns(f):
    t, b = _line(f, "HighLipBottom"), _line(f, "LowLipTop")
    lo, hi = max(t[0, 0], b[0, 0]), min(t[-1, 0], b[-1, 0])
    x = np.linspace(lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo), 15)
    return x, np.interp(x, *t.T), np.interp(x, *b.T)


def _sample(a, x, ys):
    return cv2.remap(a, np.broadcast_to(x, ys.shape).astype(np.float32), ys.astype(np.float32),
                     cv2.INTER_LINEAR)


def interior_stats(rgb, f, n=12):
    """(mean Lab, L* profile of n rows from the upper inner lip down to the lower one)."""
    x, yt, yb = _columns(f)
    t = (np.arange(n) + 0.5) / n
    s = _sample(_lab(rgb), x, yt[None] + t[:, None] * (yb - yt)[None])
    return s.reshape(-1, 3).mean(0), s[..., 0].mean(1)


def edge_gradient(rgb, f):
    """The harshest |dL*/dy| within 3 px of each inner lip line, median over the middle columns."""
    x, yt, yb = _columns(f)
    g = np.abs(np.gradient(cv2.GaussianBlur(_lab(rgb)[..., 0], (0, 0), 0.5), axis=0))
    return [float(np.median(_sample(g.astype(np.float32), x, y[None] + np.arange(-3, 4)[:, None])
                            .max(0))) for y in (yt, yb)]


@pytest.fixture(scope="module")
def opened(imm):
    """(real photo, its features, FIX's neutral→those features warp, target) for the two subjects
    among the first eight whose state-6 mouth opens widest while their neutral one is closed."""
    def opening(f):
        return float((_line(f, "LowLipTop")[:, 1] - _line(f, "HighLipBottom")[:, 1]).max())
    cands = []
    for s in range(1, 9):
        neutral, free = load_subject(imm, s, 1, estimate=True), load_subject(imm, s, 6, estimate=True)
        if opening(neutral) < 1 and opening(free) > 8:
            cands.append((opening(free), s, neutral, free))
    assert len(cands) >= 2
    out = []
    for _, s, neutral, free in sorted(cands, key=lambda c: -c[0])[:2]:
        target = remove_rigid_motion(neutral, free)
        warped = FixWarper(_photo(imm, s, 1), neutral).render(target, fill=False)
        out.append((_photo(imm, s, 6), free, warped, target))
    return out


def test_generic_fill_is_closer_to_real_open_mouths_than_a_black_inside(opened):
    black = np.zeros((120, 240, 3), np.uint8)
    d_fill, d_black, p_fill, p_black = [], [], [], []
    for real, free, warped, target in opened:
        m_real, prof_real = interior_stats(real, free)
        m_fill, prof_fill = interior_stats(fill_mouth(warped, target), target)
        m_black, prof_black = interior_stats(fill_mouth(warped, target, black), target)
        d_fill.append(np.linalg.norm(m_fill - m_real))
        d_black.append(np.linalg.norm(m_black - m_real))
        p_fill.append(np.abs(prof_fill - prof_real).mean())
        p_black.append(np.abs(prof_black - prof_real).mean())
        # red-brown like the real inside (a* > 0: towards red), not grey
        assert m_fill[1] > 5, m_fill
    print(f"\nmean Lab distance to the real inside: generic {np.mean(d_fill):.1f}, "
          f"black {np.mean(d_black):.1f}; L* profile {np.mean(p_fill):.1f} vs {np.mean(p_black):.1f}")
    assert np.mean(d_fill) < np.mean(d_black)
    assert np.mean(p_fill) < np.mean(p_black)


def test_fill_edge_is_soft_like_the_real_photos_and_the_lips_stay(opened):
    real_e, fill_e = [], []
    for real, free, warped, target in opened:
        filled = fill_mouth(warped, target)
        real_e.append(edge_gradient(real, free))
        fill_e.append(edge_gradient(filled, target))
        # the lips' outer edges: the fill does not reach them
        for name in ("HighLipTop", "LowLipBottom"):
            p = np.round(_line(target, name)[1:-1]).astype(int)
            assert np.array_equal(filled[p[:, 1], p[:, 0]], warped[p[:, 1], p[:, 0]])
    real_e, fill_e = np.mean(real_e), np.mean(fill_e)
    print(f"\nedge |dL*/dy| at the inner lips: real {real_e:.1f}, generic fill {fill_e:.1f}")
    # as soft as the real photos' within the marking noise of the estimated inner lips
    assert fill_e < 1.15 * real_e


@pytest.fixture(scope="module")
def demo_band(assets):
    """The demo's 'e' (its band a few rows tall): the frame, the band and the region's offset."""
    gen = make_generator("fix", load_character("demo"), 512)
    model = gen.model
    state = FaceState(0.0, visemes={"e": 1.0})
    x0, y0, x1, y1 = model.roi
    local = gen.target_features(state).transformed(lambda p: p - np.array([x0, y0]))
    _, _, gap = model._warper._region_maps(local)
    assert gap is not None
    return gen.render(state)[y0:y1, x0:x1], gap


def test_demo_band_is_dark_red_brown_and_ramps_down_from_the_teeth(demo_band):
    img, gap = demo_band
    bh, bw = gap.mask.shape
    lab = _lab(img[gap.y0:gap.y0 + bh, gap.x0:gap.x0 + bw])
    cols = np.arange(int(0.3 * bw), int(0.7 * bw))
    full = gap.mask[:, cols] > 0.99
    assert full.sum(0).min() >= 2
    band = lab[:, cols][full]
    assert 15 < band[:, 0].mean() < 45 and band[:, 1].mean() > 8, band.mean(0)
    # down each column: the teeth above, the band's first row, its darkest — a ramp, not a step
    L = lab[..., 0][:, cols]
    first = np.argmax(full, axis=0)
    above, top = L[first - 1, np.arange(len(cols))], L[first, np.arange(len(cols))]
    darkest = np.where(full, L, np.inf).min(0)
    assert np.mean(above > top) > 0.9 and np.mean(top > darkest + 3) > 0.8

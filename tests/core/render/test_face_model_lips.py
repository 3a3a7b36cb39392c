"""The lips close on m/p/b while talking, even on a base photo whose lips are apart (the demo's
smiling astronaut): the viseme FTFs were learned from closed-mouth neutral faces."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.face.imm import load_asf
from core.face.newareas import mouth_split
from core.fml.state import FaceState
from core.render.face_model import FaceModel, close_lips, mouth_opening
from core.render.generators.fix import FixGenerator


@pytest.fixture(scope="module")
def model(demo):
    return FixGenerator(demo, 512).model  # the astronaut's own size: lips 7 px apart


def _opening(model, visemes):
    return mouth_opening(model.target(FaceState(0, visemes=visemes)))


def test_the_demo_base_has_its_lips_apart_and_the_warp_shows_its_own_mouth(model):
    assert mouth_opening(model.features) > 0.1 * model.frame.es
    # one notion of an open base: the warp splits the photo's mouth, so no fill_mouth on top
    assert model._warper.mouth is not None and not model._fill


def test_m_closes_the_lips_and_open_visemes_open_beyond_the_photo(model):
    base = mouth_opening(model.features)
    m = _opening(model, {"m": 1.0})
    assert m == pytest.approx(0.0, abs=0.05) and base > 5  # the lips touch (was 7.1, then 1 px)
    assert _opening(model, {"v": 1.0}) == pytest.approx(0.0, abs=0.05)
    for v in ("A", "a", "e", "o"):
        assert _opening(model, {v: 1.0}) > 1.2 * base, v
    # an m the viseme track fades in (0.83 of a two-frame run at 25 fps) is sealed too
    assert _opening(model, {"m": 0.83, "A": 0.17}) == pytest.approx(0.0, abs=0.05)
    # a neighbour's share only partly closes them
    assert 0.5 < _opening(model, {"m": 0.4, "A": 0.6}) < base


def test_no_talking_is_the_photo_exactly(model):
    base = model._base_points
    for state in (FaceState(0), FaceState(0, visemes={"m": 0.0}),
                  FaceState(0, visemes={"NULL": 1.0})):
        assert np.array_equal(model.target(state).all_points(), base)


def test_close_lips_meets_at_the_midline(model):
    f = model.features
    c = close_lips(f)
    assert mouth_opening(c) < 1e-9
    top, low = f.lines["HighLipBottom"].points, f.lines["LowLipTop"].points
    ct, cl = c.lines["HighLipBottom"].points, c.lines["LowLipTop"].points
    mid = len(top) // 2
    assert ct[mid, 1] - top[mid, 1] == pytest.approx(low[mid, 1] - cl[mid, 1], abs=0.5)
    assert np.array_equal(ct[:, 0], top[:, 0])  # only up and down
    # the lower outer lip follows the lower inner one; the chin part of it
    lb = f.lines["LowLipBottom"].points
    moved = c.lines["LowLipBottom"].points[:, 1] - lb[:, 1]
    assert moved.min() < -0.5 * (low[mid, 1] - top[mid, 1]) / 2
    assert moved.min() < c.points["Chin"][1] - f.points["Chin"][1] < 0
    assert close_lips(c).all_points() == pytest.approx(c.all_points(), abs=0.2)  # stays shut


def test_a_closed_mouth_base_is_unaffected(demo, imm):
    img = cv2.cvtColor(cv2.imread(str(imm / "01-1m.jpg")), cv2.COLOR_BGR2RGB)
    f = load_asf(imm / "01-1m.asf", size=(img.shape[1], img.shape[0]))
    assert mouth_split(img, f) is None
    model = FaceModel(demo, img, f)
    assert model._fill and not model._closable
    state = FaceState(0, visemes={"m": 0.7, "A": 0.3})
    want = model._base_points + 0.7 * model._disp["viseme:m"] + 0.3 * model._disp["viseme:A"]
    assert model.target(state).all_points() == pytest.approx(want, abs=1e-9)


def test_touching_lips_are_unaffected(demo, model):
    f = model.features.copy()
    f.lines["LowLipTop"].points = f.lines["HighLipBottom"].points.copy()
    assert np.array_equal(close_lips(f).all_points(), f.all_points())
    closed = FaceModel(demo, model.image, f)
    assert closed._fill and not closed._closable


def test_talking_lips_meet_and_never_cross_on_an_open_base(model):
    for state in ({"v": 1.0}, {"m": 1.0}, {"m": 0.6, "v": 0.4}, {"m": 0.8, "e": 0.2}):
        t = model.target(FaceState(0, visemes=state))
        top, low = t.lines["HighLipBottom"].points, t.lines["LowLipTop"].points
        lo, hi = top[:, 0].min(), top[:, 0].max()  # the middle half (the corners meet)
        x = np.linspace(lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo), 40)
        order_t, order_l = np.argsort(top[:, 0]), np.argsort(low[:, 0])
        gap = (np.interp(x, low[order_l, 0], low[order_l, 1])
               - np.interp(x, top[order_t, 0], top[order_t, 1]))
        assert gap.min() > -0.05, state  # touching, not crossed
        assert np.median(gap) < 0.3, state

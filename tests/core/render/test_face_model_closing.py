"""Closing lips measured in the rendered image, on the demo astronaut (her lips are apart in the
photo, upper teeth showing): at m/p/b the lip pixels meet (no dark band, no teeth between them),
an open viseme still shows the newly appeared dark band, and a character with a profile photo
fills that band as the frontal path does."""
from __future__ import annotations


import cv2
import numpy as np
import pytest

from core.fml.state import FaceState
from core.render.face_model import mouth_opening
from core.render.generators import make_generator
from core.render.player import Player

STORY = "<fml><story><act><talk>mama maybe</talk></act></story></fml>"


def _line_y(features, name, x):
    p = features.lines[name].points
    o = np.argsort(p[:, 0])
    return np.interp(x, p[o, 0], p[o, 1])


def _columns(features, middle=0.6):
    p = features.lines["HighLipBottom"].points[:, 0]
    mid, half = (p.min() + p.max()) / 2, middle / 2 * (p.max() - p.min())
    return np.arange(int(np.ceil(mid - half)), int(np.floor(mid + half)) + 1)


def not_lip(image, features, reference=None, bodies=False):
    """Per column of the mouth's middle, the mean number of pixels between the outer lip lines
    that are (teeth, dark mouth), and the lips' (brightness, colourfulness) they were told by.
    Teeth: 20 levels brighter than the lips and under 0.7 of their colourfulness; dark: under
    0.6 of their brightness. bodies: the lips only (the photo's opening left out)."""
    rgb = image.astype(np.float64)
    luma = rgb @ [0.299, 0.587, 0.114]
    ratio = np.ptp(rgb, axis=2) / np.maximum(luma, 1.0)
    xs = _columns(features)
    rows = np.arange(luma.shape[0])[:, None]
    y = {n: _line_y(features, n, xs) for n in ("HighLipTop", "HighLipBottom", "LowLipTop",
                                                 "LowLipBottom")}
    mouth = (rows >= y["HighLipTop"]) & (rows <= y["LowLipBottom"])
    if bodies:
        mouth &= ~((rows > y["HighLipBottom"]) & (rows < y["LowLipTop"]))
    L, R = luma[:, xs], ratio[:, xs]
    lip, lip_ratio = reference or (np.median(L[mouth]), np.median(R[mouth]))
    teeth = mouth & (L > lip + 20) & (R < 0.7 * lip_ratio)
    dark = mouth & (L < 0.6 * lip)
    return teeth.sum(0).mean(), dark.sum(0).mean(), (lip, lip_ratio)


@pytest.fixture(scope="module")
def photo(demo):
    """The photo's lips alone (its highlights count as 'teeth' too): what a closed mouth shows."""
    teeth, dark, reference = not_lip(demo.image, demo.features, bodies=True)
    return teeth, dark, reference


@pytest.fixture(scope="module")
def talking(demo):
    player = Player(demo, size=512, sound=False)  # the photo's own size: lips ~7 px apart
    player.load(STORY)
    frames = []
    for i in range(int(player.duration_ms // 40)):
        state = player.state_at(i * 40.0)
        if state.visemes:
            key = max(state.visemes, key=state.visemes.get)
            frames.append((key, state, player.generator.target_features(state),
                           player.render_frame(i * 40.0)))
    return demo, player, frames


def test_the_photo_shows_teeth_between_its_lips(demo, photo):
    teeth, dark, reference = not_lip(demo.image, demo.features, photo[2])
    assert mouth_opening(demo.features) > 5 and teeth > photo[0] + 3


def test_lips_meet_in_the_image_at_every_m_of_mama_maybe(talking, photo):
    _, _, frames = talking
    closing = [(s, t, img) for key, s, t, img in frames if key == "m"]
    assert len(closing) >= 4  # m, m, m(aybe), (ma)b(e), two frames each at 25 fps
    for state, target, image in closing:
        assert mouth_opening(target) < 0.05, state.visemes  # the features touch
        teeth, dark, _ = not_lip(image, target, photo[2])
        # no dark band, and no teeth beyond the lips' own highlights (a 1 px row of teeth
        # between lips 1 px apart counted 0.1-0.6 here, 1.4 at 3 px)
        assert dark == 0, state.visemes
        assert teeth - photo[0] < 0.1, (state.visemes, teeth, photo[0])


def test_open_visemes_still_show_the_dark_band_and_the_teeth(talking, photo):
    _, _, frames = talking
    opened = [(s, t, img) for key, s, t, img in frames if key in ("A", "e") and
              max(s.visemes.values()) > 0.99]
    assert opened
    for state, target, image in opened:
        teeth, dark, _ = not_lip(image, target, photo[2])
        assert dark > 1.5 and teeth - photo[0] > 3, (state.visemes, dark, teeth)


def test_rest_between_words_is_the_photo(talking):
    demo, player, _ = talking
    rest = player.render_frame(player.duration_ms + 200)
    assert np.abs(rest.astype(int) - demo.image).max() <= 1


@pytest.mark.parametrize("head", [{}, {"yaw": 20.0}])
def test_the_profile_path_fills_the_opened_band_as_the_frontal_one(demo, with_profile, head):
    one, two = make_generator("fix", demo, 512), make_generator("fix", with_profile, 512)
    assert two.model._second is not None and one.model._second is None
    state = FaceState(0.0, visemes={"A": 1.0}, head=head)
    target = one.target_features(state)
    a, b = one.render(state), two.render(state)
    _, dark_a, reference = not_lip(a, target)
    _, dark_b, _ = not_lip(b, target, reference)
    assert dark_a > 1.5
    # the band is the in-mouth image's, not the brightened photo's stretched mouth
    assert dark_b > 0.8 * dark_a, (dark_a, dark_b)
    lips = np.zeros(a.shape[:2], np.uint8)
    L = target.lines
    poly = np.concatenate([L["HighLipTop"].points[np.argsort(L["HighLipTop"].points[:, 0])],
                           L["LowLipBottom"].points[np.argsort(-L["LowLipBottom"].points[:, 0])]])
    cv2.fillPoly(lips, [np.round(poly).astype(np.int32)], 1)
    inside = lips.astype(bool)
    # the lips and the mouth stay the base photo's: the second photo repairs the hidden side only
    assert np.abs(a[inside].astype(int) - b[inside]).mean() < 6
    if head:  # and it does show where the turn stretches
        assert (np.abs(a.astype(int) - b).sum(-1) > 30).mean() > 0.001

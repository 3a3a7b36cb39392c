"""core.face.lip_prior on a real one-person smile FTF (IMM subject 3): what it keeps and what it
damps, and that `ftf.learn` uses it only for one person's expression."""
from __future__ import annotations

import numpy as np
import pytest

from core.face import ftf
from core.face.imm import load_subject
from core.face.lip_prior import LIP_LINES, damp_lip_shape


@pytest.fixture(scope="module")
def smile(imm):
    return ftf.learn([(load_subject(imm, 3, 1), load_subject(imm, 3, 2))], "expr:smile",
                     lip_shape=1.0)


def _opening(features, mapping=None):
    """Outer lips' mean vertical gap at the top line's x positions, after adding `mapping`."""
    top, bot = (features.lines[n].points + (mapping.lines[n].points if mapping else 0)
                for n in ("HighLipTop", "LowLipBottom"))
    o = np.argsort(bot[:, 0])
    return float(np.mean(np.interp(top[1:-1, 0], bot[o, 0], bot[o, 1]) - top[1:-1, 1]))


def test_keep_one_changes_nothing(smile):
    out = damp_lip_shape(smile.source, smile.mapping, 1.0)
    for n, line in smile.mapping.lines.items():
        assert np.array_equal(out.lines[n].points, line.points)


def test_corners_and_other_features_stay_whole(smile):
    out = damp_lip_shape(smile.source, smile.mapping, 0.0)
    for n in smile.mapping.lines:
        a, b = smile.mapping.lines[n].points, out.lines[n].points
        if n in LIP_LINES:  # the corners' vectors: x whole; y only loses the parting
            assert np.allclose(a[[0, -1], 0], b[[0, -1], 0])
        else:
            assert np.array_equal(a, b), n


def test_parting_damped_by_the_fraction(smile):
    s = smile.source
    grown = _opening(s, smile.mapping) - _opening(s)
    assert grown > 0.02  # this model parts the lips when smiling
    for keep in (0.0, 0.5):
        kept = _opening(s, damp_lip_shape(s, smile.mapping, keep)) - _opening(s)
        assert kept == pytest.approx(keep * grown, abs=0.1 * abs(grown) + 1e-3), keep


def test_learn_damps_only_one_persons_expression(imm):
    n3, s3, n4, s4 = (load_subject(imm, p, k) for p, k in ((3, 1), (3, 2), (4, 1), (4, 2)))
    one = ftf.learn([(n3, s3)], "expr:smile")
    both = ftf.learn([(n3, s3), (load_subject(imm, 3, 5), s3)], "expr:smile", models=["3", "3"])
    two_people = ftf.learn([(n3, s3), (n4, s4)], "expr:smile")
    whole = ftf.learn([(n3, s3)], "expr:smile", lip_shape=1.0)
    assert not np.allclose(one.mapping.lines["LowLipBottom"].points,
                           whole.mapping.lines["LowLipBottom"].points)
    assert both.models == ["3"]
    assert _opening(both.source, both.mapping) - _opening(both.source) < \
        _opening(whole.source, whole.mapping) - _opening(whole.source)
    undamped = ftf.learn([(n3, s3), (n4, s4)], "expr:smile", lip_shape=1.0)
    for n in two_people.mapping.lines:
        assert np.array_equal(two_people.mapping.lines[n].points, undamped.mapping.lines[n].points)
    turn = ftf.learn([(n3, load_subject(imm, 3, 4))], "head:yaw+30")
    assert np.array_equal(turn.mapping.lines["LowLipBottom"].points,
                          ftf.learn([(n3, load_subject(imm, 3, 4))], "head:yaw+30",
                                    lip_shape=1.0).mapping.lines["LowLipBottom"].points)

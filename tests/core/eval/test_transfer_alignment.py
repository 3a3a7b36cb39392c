"""Which lines the transfer experiment's similarity alignment is fitted on, and why it matters."""
from __future__ import annotations

import pytest

from core.errors import ShowFaceError
from core.eval.measures import EXPRESSION_STABLE_LINES, feature_distance
from core.eval.transfer import alignment_lines
from core.face.align import interocular
from core.face.imm import ANNOTATED_LINES, LIP_LINES, imm_path, load_asf


def test_expressions_align_on_stable_lines_turns_on_all():
    assert set(alignment_lines(2)) == set(EXPRESSION_STABLE_LINES) & set(ANNOTATED_LINES)
    assert not set(alignment_lines(2)) & set(LIP_LINES)
    assert alignment_lines(3) == alignment_lines(4) == ANNOTATED_LINES
    assert alignment_lines(2, "all") == ANNOTATED_LINES
    assert alignment_lines(3, "stable") == alignment_lines(2)
    with pytest.raises(ShowFaceError):
        alignment_lines(2, "lips")


def test_aligning_on_all_lines_absorbs_part_of_a_lip_error(imm):
    """Lips put 6 px too low: measured against the stable lines the error is the full 6 px; an
    alignment fitted on every line moves the prediction to meet the lips half-way."""
    truth = load_asf(imm_path(imm, 5, 1))
    pred = truth.copy()
    for n in LIP_LINES:
        pred.lines[n].points[:, 1] += 6.0
    full = 6.0 / interocular(truth)
    stable = feature_distance(pred, truth, LIP_LINES, align_lines=alignment_lines(2))
    every = feature_distance(pred, truth, LIP_LINES, align_lines=ANNOTATED_LINES)
    assert stable == pytest.approx(full, rel=1e-6)
    assert every < 0.95 * full

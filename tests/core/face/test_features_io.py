"""features.json: round trip of real IMM features, and errors for malformed files."""
from __future__ import annotations

import json

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face.features import FORMAT, FaceFeatures
from core.face.imm import load_subject


def test_real_features_survive_a_json_round_trip(imm, tmp_path):
    f = load_subject(imm, 7, 6, estimate=True)  # open mouth: inner lips parted
    path = tmp_path / "features.json"
    f.save(path)
    g = FaceFeatures.load(path)
    assert g == f
    assert set(g.lines) == set(f.lines) and set(g.points) == set(f.points)
    for n in f.lines:
        assert g.lines[n].control == f.lines[n].control
        assert np.abs(g.lines[n].points - f.lines[n].points).max() <= 5e-4  # 3 decimals
    assert json.loads(path.read_text())["format"] == FORMAT


@pytest.mark.parametrize("text,message", [
    ("{", "not valid JSON"),
    ('{"format": "x"}', "not a features file"),
    (json.dumps({"format": FORMAT, "lines": {"Mouth": {"points": [[0, 0], [1, 1]]}}}),
     "unknown feature line 'Mouth'"),
    (json.dumps({"format": FORMAT, "lines": {"Nose": {"points": [[0, 0]]}}}), "at least two"),
    (json.dumps({"format": FORMAT, "lines": {"Nose": {"points": [[0, 0], [1, 1]],
                                                     "control": [0, 5]}}}), "control indices"),
])
def test_malformed_features_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "f.json"
    path.write_text(text)
    with pytest.raises(ShowFaceError, match=message) as exc:
        FaceFeatures.load(path)
    assert str(path) in str(exc.value)

"""FTF learning, applying, mixing, files and the library, on real IMM features."""
from __future__ import annotations

import json

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face import ftf
from core.face.align import Similarity, normalized
from core.face.imm import load_subject


@pytest.fixture(scope="module")
def people(imm):
    return {p: {s: load_subject(imm, p, s, estimate=True) for s in (1, 2, 4)} for p in (1, 2, 3)}


def _max_diff(a, b):
    return max(float(np.abs(a.lines[n].points - b.lines[n].points).max()) for n in a.lines)


def test_amount_zero_changes_nothing_exactly(people):
    f = ftf.learn([(people[1][1], people[1][2])], "expr:smile")
    base = people[2][1]
    out = ftf.apply(f, base, 0.0)
    for n, line in base.lines.items():
        assert np.array_equal(out.lines[n].points, line.points)
    for n, p in base.points.items():
        assert np.array_equal(out.points[n], p)
    mixed = ftf.apply_mix(base, [(f, 0.0)], (f, 0.0))
    assert all(np.array_equal(mixed.lines[n].points, base.lines[n].points) for n in base.lines)


def test_an_ftf_applied_to_its_own_model_gives_the_destination_up_to_head_motion(people):
    src, dst = people[1][1], people[1][2]
    f = ftf.learn([(src, dst)], "expr:smile", symmetric=False, rigid=None, lip_shape=1.0)
    out = ftf.apply(f, src)
    assert _max_diff(out, dst) < 1e-6
    # with the head motion removed it lands on dst moved back by that motion
    g = ftf.learn([(src, dst)], "expr:smile", symmetric=False)
    assert _max_diff(ftf.apply(g, src), dst) < 10  # pixels: only the head's small shift


def test_normalization_follows_the_base_size_and_rotation(people):
    f = ftf.learn([(people[1][1], people[1][2])], "expr:smile")
    base = people[2][1]
    sim = Similarity(1.7, 0.3, 40.0, -25.0)
    moved = base.transformed(sim.apply)
    a = ftf.apply(f, base).transformed(sim.apply)
    b = ftf.apply(f, moved)
    assert _max_diff(a, b) < 1e-6


def test_mix_is_linear_and_half_amount_is_half_way(people):
    smile = ftf.learn([(people[1][1], people[1][2])], "expr:smile")
    other = ftf.learn([(people[3][1], people[3][2])], "expr:smile2")
    base = people[2][1]
    mix = ftf.apply_mix(base, [(smile, 0.5), (other, 0.25)])
    d1, d2 = ftf.displacement(smile, base), ftf.displacement(other, base)
    for n, line in base.lines.items():
        want = line.points + 0.5 * d1.lines[n].points + 0.25 * d2.lines[n].points
        assert np.allclose(mix.lines[n].points, want)
    half = ftf.apply(smile, base, 0.5)
    full = ftf.apply(smile, base, 1.0)
    for n, line in base.lines.items():
        assert np.allclose(half.lines[n].points, (line.points + full.lines[n].points) / 2)


def test_perspective_calibration_of_a_turn_over_a_smile(people):
    smile = ftf.learn([(people[1][1], people[1][2])], "expr:smile")
    turn = ftf.learn([(people[1][1], people[1][4])], "head:yaw+30")
    base = people[2][1]
    plain_turn = ftf.apply(turn, base)
    assert _max_diff(ftf.apply_mix(base, [(smile, 0.0)], (turn, 1.0)), plain_turn) < 1e-9
    calibrated = ftf.calibrate(turn, [(smile, 1.0)])
    # eq. 4.12: the calibrated FTF's source is the smiling frontal model (in its face frame)
    assert _max_diff(calibrated.source, normalized(ftf.apply(smile, turn.source))) < 1e-9
    both = ftf.apply_mix(base, [(smile, 1.0)], (turn, 1.0))
    assert both.lines["HighLipTop"].points.shape == base.lines["HighLipTop"].points.shape
    assert _max_diff(both, plain_turn) > 1.0  # the smile is still there on the turned face


def test_many_models_combine(people):
    pairs = [(people[p][1], people[p][2]) for p in (1, 2, 3)]
    f = ftf.learn(pairs, "expr:smile", models=["01", "02", "03"])
    assert f.models == ["01", "02", "03"]
    assert set(f.mapping.lines) == set(f.source.lines)
    for n in f.source.lines:
        assert f.mapping.lines[n].points.shape == f.source.lines[n].points.shape


def test_ftf_file_round_trip_and_library(people, tmp_path):
    f = ftf.learn([(people[1][1], people[1][4])], "head:yaw+30")
    path = tmp_path / "turn.json"
    ftf.save(f, path)
    g = ftf.load(path)
    assert g.state == "head:yaw+30" and g.scaling == f.scaling and g.models == f.models
    base = people[2][1]
    assert _max_diff(ftf.apply(f, base), ftf.apply(g, base)) < 1e-3
    lib = ftf.FtfLibrary(tmp_path / "lib")
    written = lib.add(f)
    assert written.name == "head_yawp30.json"
    lib.add(ftf.learn([(people[1][1], people[1][2])], "expr:smile"))
    again = ftf.FtfLibrary(tmp_path / "lib")
    assert again.keys() == ["expr:smile", "head:yaw+30"] and "expr:smile" in again
    with pytest.raises(ShowFaceError, match="no FTF for 'viseme:A'"):
        again.get("viseme:A")


def test_malformed_ftf_files_are_reported(tmp_path, people):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ShowFaceError, match="not valid JSON"):
        ftf.load(bad)
    bad.write_text(json.dumps({"format": "something/else"}))
    with pytest.raises(ShowFaceError, match="not an FTF file"):
        ftf.load(bad)
    data = ftf.to_dict(ftf.learn([(people[1][1], people[1][2])], "expr:smile"))
    data["mapping"]["lines"]["Nose"] = {"points": [[0, 0], [0, 0]], "control": []}
    bad.write_text(json.dumps(data))
    with pytest.raises(ShowFaceError, match="does not match the source features at Nose"):
        ftf.load(bad)
    with pytest.raises(ShowFaceError):
        ftf.load(tmp_path / "missing.json")

"""`showface eval realism` on three IMM people: the report's files, numbers in range, and bad
input giving exit 2."""
from __future__ import annotations

import json

import pytest

from core.cli import main


@pytest.fixture(scope="module")
def realism_report(imm, tmp_path_factory):
    out = tmp_path_factory.mktemp("realism")
    rc = main(["eval", "realism", str(imm), "-o", str(out), "--subjects", "3",
               "--states", "smile,turn_left"])
    assert rc == 0
    return out


def test_report_files(realism_report):
    for name in ("report.md", "report.json", "realism_feature_per_person.png",
                 "realism_image_per_person.png", "realism_strip.png"):
        path = realism_report / name
        assert path.is_file() and path.stat().st_size > 500, name
    assert (realism_report / "realism_strip.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (realism_report / "report.md").read_text()
    assert "eq. 6.2" in md and "C-9" in md and "not measured" in md and "IMM face database" in md


def test_numbers_in_range(realism_report):
    data = json.loads((realism_report / "report.json").read_text())["realism"]
    assert data["subjects"] == [1, 2, 3]
    assert data["generators"] == ["none", "fix", "morph"]
    for state in ("smile", "turn_left"):
        v = data["per_state"][state]
        assert v["none"]["feature_ratio_to_floor"] == pytest.approx(1.0)
        assert v["none"]["folded_fraction"] == 0.0
        for g in ("none", "fix", "morph"):
            x = v[g]
            assert 0.0 < x["feature_D_iod"] < 0.5       # misplacement well under one IOD
            assert 0.0 < x["image_D"] < 1.0             # 1 - SSIM of different photos
            assert 0.0 <= x["validity_pass"] <= 1.0
            assert 0.0 <= x["folded_fraction"] < 0.2
            assert set(x["feature_regions_iod"]) == {"mouth", "eyes", "brows", "nose", "jaw"}
        # a head turn moves every feature: FTFs learned on two other people must get closer
        # to the real turned face than the frontal photo itself
    assert v["fix"]["feature_D_iod"] < v["none"]["feature_D_iod"]
    assert len(data["per_person_feature_D"]["smile"]["fix"]) == 3


def test_criteria_table(realism_report):
    rows = json.loads((realism_report / "report.json").read_text())["criteria"]
    assert [r["code"] for r in rows] == [f"C-{i}" for i in range(1, 10)]
    by = {r["code"]: r["measured"] for r in rows}
    assert "eq. 6.2" in by["C-1"] and by["C-5"] == "not measured"


def test_bad_data_folder_is_exit_2(tmp_path, capsys):
    assert main(["eval", "realism", str(tmp_path / "missing"), "-o", str(tmp_path / "r")]) == 2
    assert "not found" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["eval", "realism", str(tmp_path / "empty"), "-o", str(tmp_path / "r")]) == 2
    assert main(["eval", "realism", str(tmp_path), "-o", str(tmp_path / "r"),
                 "--generators", "nope"]) == 2

"""`showface features detect`, `showface ftf learn` and `showface ftf apply` on IMM files."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.cli import main
from core.face import detect, ftf
from core.face.features import FaceFeatures
from core.face.imm import load_asf


def test_learn_then_apply_features_and_image(imm, tmp_path, capsys):
    out = tmp_path / "smile.json"
    assert main(["ftf", "learn", str(imm / "02-1m.asf"), str(imm / "02-2m.asf"),
                 str(imm / "04-1m.asf"), str(imm / "04-2m.asf"), "-o", str(out),
                 "--state", "expr:smile"]) == 0
    learned = ftf.load(out)
    assert learned.state == "expr:smile" and learned.models == ["02-1m", "04-1m"]
    base = load_asf(imm / "01-1m.asf", estimate=True)
    base.save(tmp_path / "base.json")
    # amount 0: the features come back unchanged
    assert main(["ftf", "apply", str(out), "--features", str(tmp_path / "base.json"),
                 "--amount", "0", "--features-out", str(tmp_path / "same.json")]) == 0
    assert FaceFeatures.load(tmp_path / "same.json") == FaceFeatures.load(tmp_path / "base.json")
    assert main(["ftf", "apply", str(out), "--image", str(imm / "01-1m.jpg"),
                 "--features", str(tmp_path / "base.json"), "-o", str(tmp_path / "out.png"),
                 "--features-out", str(tmp_path / "moved.json")]) == 0
    moved = FaceFeatures.load(tmp_path / "moved.json")
    corner_shift = moved.lines["HighLipTop"].points[0] - base.lines["HighLipTop"].points[0]
    assert np.linalg.norm(corner_shift) > 2  # the mouth corner moved
    img = cv2.imread(str(tmp_path / "out.png"))
    assert img.shape == (480, 640, 3)
    before = cv2.imread(str(imm / "01-1m.jpg"))
    x0, y0 = base.lines["HighLipTop"].points.min(axis=0).astype(int) - 10
    x1, y1 = base.lines["LowLipBottom"].points.max(axis=0).astype(int) + 10
    diff = np.abs(img[y0:y1, x0:x1].astype(int) - before[y0:y1, x0:x1]).mean()
    assert diff > 2  # the mouth changed in the image
    assert "expr:smile at 1" in capsys.readouterr().out


@pytest.mark.skipif(not detect.available(), reason="dlib not installed (showface[detect])")
def test_features_detect(imm, tmp_path):
    assert main(["features", "detect", str(imm / "05-1m.jpg"), "-o", str(tmp_path / "f.json")]) == 0
    f = FaceFeatures.load(tmp_path / "f.json")
    assert f.size == (640, 480) and "HighLipTop" in f.lines


@pytest.mark.parametrize("argv,message", [
    (["ftf", "learn", "a.json", "-o", "x.json"], "give SRC DST pairs"),
    (["ftf", "apply", "missing.json", "--features", "f.json", "--features-out", "o.json"],
     "FTF file not found"),
    pytest.param(["features", "detect", "/no/such/photo.jpg", "-o", "f.json"],
                 "cannot read the photo", marks=pytest.mark.skipif(
                     not detect.available(), reason="dlib not installed (showface[detect])")),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_bad_amount_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["ftf", "apply", "x.json", "--features", "f.json", "--amount", "lots"])
    assert exc.value.code == 2
    assert "must be a number" in capsys.readouterr().err

"""`showface eval timeliness --quick` and `showface eval all` on a small subset; cancelling."""
from __future__ import annotations

import json

import pytest

from core.cli import main
from core.eval.progress import EvalCancelled
from core.eval.realism import run_realism
from core.eval.timeliness import machine


def test_timeliness_report(tmp_path):
    out = tmp_path / "t"
    assert main(["eval", "timeliness", "-o", str(out), "--quick"]) == 0
    r = json.loads((out / "report.json").read_text())["timeliness"]
    assert (out / "timeliness_fps.png").stat().st_size > 500
    for g in ("fix", "morph"):
        assert r["fps"][g]["256"] > 0.1
        assert r["frames"][g]["256"]["width"] == 256
    rt = r["render"]
    assert rt["frames"] > 10 and rt["duration_s"] > 0.5
    assert rt["wall_s"] > 0 and rt["real_time_factor"] == pytest.approx(rt["wall_s"] / rt["duration_s"])
    md = (out / "report.md").read_text()
    assert r["machine"]["cpu"] in md and "Real-time factor" in md


def test_machine_description():
    m = machine()
    assert m["logical_cpus"] >= 1 and m["memory_gib"] > 0.1
    assert m["cpu"] and m["python"].count(".") == 2 and m["opencv"]


def test_bad_sizes_are_exit_2(tmp_path):
    assert main(["eval", "timeliness", "-o", str(tmp_path / "t"), "--sizes", "8"]) == 2
    (tmp_path / "file").write_text("x")
    assert main(["eval", "timeliness", "-o", str(tmp_path / "file"), "--quick"]) == 2


def test_all_writes_the_combined_table(imm, grid, tmp_path):
    out = tmp_path / "all"
    assert main(["eval", "all", "-o", str(out), "--imm", str(imm), "--grid", str(grid),
                 "--subjects", "2", "--states", "smile", "--generators", "fix",
                 "--clips", "1", "--train", "3", "--quick"]) == 0
    data = json.loads((out / "report.json").read_text())
    assert {"realism", "lipsync", "timeliness", "criteria"} <= set(data)
    by = {r["code"]: r["measured"] for r in data["criteria"]}
    assert "eq. 6.2" in by["C-1"] and "lip-sync" in by["C-1"]
    assert "fps" in by["C-4"] and "cepstral" in by["C-3"] and "eq. 6.3" in by["C-3"]
    assert "viseme" in by["C-2"] and "personalization" in by["C-2"]
    assert by["C-5"] == by["C-6"] == by["C-7"] == "not measured"
    md = (out / "report.md").read_text()
    for png in ("realism_strip.png", "lipsync_mouth.png", "timeliness_fps.png"):
        assert f"]({png})" in md and (out / png).is_file()


def test_cancel_stops_the_run(imm):
    seen = []
    with pytest.raises(EvalCancelled):
        run_realism(imm, subjects=3, states=["smile"], progress=seen.append,
                    cancelled=lambda: len(seen) >= 2)
    assert len(seen) == 2 and all(0 < f < 1 for f in seen)

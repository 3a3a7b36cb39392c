"""`showface eval transfer`: issue 3's table from the command line, on real IMM people."""
from __future__ import annotations

import json

from core.cli import main


def test_json_table_on_six_people(imm, capsys):
    assert main(["eval", "transfer", str(imm), "--subjects", "6", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {(r["state"], r["models"]) for r in rows} == {
        (s, m) for s in ("smile", "turn_right", "turn_left") for m in ("one", "all others")}
    for r in rows:
        assert r["people"] == 6
        # FIX lands closer than the untransformed features, and than the plain difference
        assert 0 < r["fix_ratio_of_means"] < 1, r
        assert r["fix_ratio_of_means"] < r["plain_ratio_of_means"], r
        assert r["met"] == (r["fix_ratio_of_means"] <= r["bound"])


def test_text_table_and_bad_input(imm, tmp_path, capsys):
    assert main(["eval", "transfer", str(imm), "--subjects", "3"]) == 0
    out = capsys.readouterr().out
    assert "smile" in out and "plain diff." in out and "bound" in out
    assert main(["eval", "transfer", str(tmp_path / "missing")]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["eval", "transfer", str(imm), "--subjects", "2"]) == 2

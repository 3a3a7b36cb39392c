"""`showface check`, `timeline --json` and `fap`, through core.cli.main and once as a process."""
from __future__ import annotations

import json
import subprocess
import sys

from core.cli import main
from core.fml import fap_file
from core.paths import ASSETS, PROJECT_ROOT

DEMO = str(ASSETS / "stories" / "demo.fml")
FIG36 = str(ASSETS / "stories" / "fig3-6-decision.fml")


def test_check_a_good_story(capsys):
    assert main(["check", DEMO]) == 0
    assert "valid FML" in capsys.readouterr().out


def test_check_reports_every_problem_as_file_line_col_and_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.fml"
    bad.write_text("<fml><story>\n<act><dance/>\n<expr kind='grin'/></act></story></fml>")
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"{bad}:2:6: unknown element <dance>")
    assert err[1].startswith(f"{bad}:3:7: unknown attribute 'kind' on <expr>")
    assert "Traceback" not in "\n".join(err)


def test_check_missing_file_and_bad_xml_exit_2(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.fml")]) == 2
    (tmp_path / "x.fml").write_text("<fml>")
    assert main(["check", str(tmp_path / "x.fml")]) == 2
    err = capsys.readouterr().err
    assert "cannot read FML file" in err and "x.fml:1:6: malformed XML" in err


def test_timeline_json_with_and_without_events(capsys):
    assert main(["timeline", FIG36, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"fps": 25, "duration_ms": 0, "pending": {"event": "user", "at_ms": 0}, "moves": []}
    assert main(["timeline", FIG36, "--json", "--event", "user=1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["pending"] is None and [mv["text"] for mv in out["moves"]] == ["Bye"]
    assert out["moves"][0]["path"] == "/fml/story/act/excl/talk[2]"
    assert main(["timeline", FIG36, "--json", "--event", "user=0@1500"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["moves"][0]["start_ms"] == 1500 and out["moves"][0]["text"] == "Hello"


def test_timeline_text_form(capsys):
    assert main(["timeline", FIG36]) == 0
    assert "waits at 0 ms for event 'user'" in capsys.readouterr().out


def test_timeline_bad_events_exit_2(capsys):
    assert main(["timeline", FIG36, "--event", "nobody=1"]) == 2
    assert main(["timeline", FIG36, "--event", "user"]) == 2
    assert main(["timeline", FIG36, "--event", "user=1@soon"]) == 2
    err = capsys.readouterr().err
    assert "declares no event 'nobody'" in err and "bad --event 'user'" in err and "bad time" in err
    for when in ("-5", "nan", "inf"):   # a story time is a finite number of ms from its start
        assert main(["timeline", FIG36, "--event", f"user=1@{when}"]) == 2
        assert f"bad time in --event 'user=1@{when}'" in capsys.readouterr().err


def test_fap_writes_a_file_at_the_given_rate(tmp_path, capsys):
    out = tmp_path / "demo.fap"
    assert main(["fap", DEMO, "-o", str(out), "--fps", "30"]) == 0
    seq = fap_file.read(out)
    assert seq.fps == 30 and seq.name == "demo" and len(seq.frames) > 30
    assert f"{out}: {len(seq.frames)} frames at 30 fps" in capsys.readouterr().out
    assert main(["fap", DEMO, "-o", str(out), "--fps", "0"]) == 2


def test_fap_to_a_folder_or_an_unwritable_place_is_exit_2(tmp_path, capsys):
    assert main(["fap", DEMO, "-o", str(tmp_path)]) == 2
    assert f"{tmp_path}: is a folder" in capsys.readouterr().err
    a_file = tmp_path / "notes.txt"
    a_file.write_text("keep me")
    assert main(["fap", DEMO, "-o", str(a_file / "demo.fap")]) == 2
    err = capsys.readouterr().err
    assert f"{a_file / 'demo.fap'}: cannot write" in err
    assert a_file.read_text() == "keep me" and sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_as_a_process_bad_input_gives_exit_2_and_no_traceback(tmp_path):
    bad = tmp_path / "bad.fml"
    bad.write_text("<fml><story><act><excl ev_name='e'/></act></story></fml>")
    run = subprocess.run([sys.executable, "-m", "core.cli", "check", str(bad)], cwd=PROJECT_ROOT,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.startswith(f"{bad}:1:24: <excl ev_name='e'> names no declared event")
    assert "Traceback" not in run.stderr
    ok = subprocess.run([sys.executable, "-m", "core.cli", "timeline", DEMO, "--json"],
                        cwd=PROJECT_ROOT, capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and json.loads(ok.stdout)["moves"]


def test_without_speech_the_estimates_are_used(monkeypatch):
    import core.fml.talk_timing as talk_timing
    monkeypatch.setitem(sys.modules, "core.speech.provider", None)   # import now fails
    assert talk_timing.speech_providers() == (None, None)
    assert main(["timeline", DEMO, "--json"]) == 0


def _read_fifo_while(fifo, run):
    """Open the FIFO's reading end (non-blocking), run the command, return (its result, bytes)."""
    import os
    import stat
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        result = run()
        chunks = []
        while True:
            try:
                chunk = os.read(reader, 65536)
            except BlockingIOError:
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode), "the pipe was replaced by a file"
    return result, b"".join(chunks)


def test_fap_into_a_pipe_writes_into_it_and_keeps_it(tmp_path, capsys):
    import os
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    code, data = _read_fifo_while(fifo, lambda: main(["fap", DEMO, "-o", str(fifo), "--fps", "10"]))
    assert code == 0 and data.startswith(b"# MPEG-4") and b"\n2.1 demo 10 " in data
    out = capsys.readouterr()
    assert out.out == "" and "frames at 10 fps" in out.err   # the summary is not in the data

"""`showface serve` as a user starts it: it says where it listens, serves the page on
loopback, stops on Ctrl-C with exit 0; a bad character is exit 2 with a message."""
from __future__ import annotations

import http.client
import re
import signal
import subprocess
import sys

import pytest

SHOWFACE = [sys.executable, "-m", "core.cli"]


def test_serve_starts_answers_and_stops(project_root):
    proc = subprocess.Popen([*SHOWFACE, "serve", "-c", "demo", "--port", "0", "--size", "64"],
                            cwd=project_root, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stderr.readline()
        found = re.search(r"at http://127\.0\.0\.1:(\d+)/", line)
        assert found, line
        conn = http.client.HTTPConnection("127.0.0.1", int(found.group(1)), timeout=10)
        conn.request("GET", "/")
        assert conn.getresponse().status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()


@pytest.mark.parametrize("args, says", [
    (["-c", "no-such-character"], "no-such-character"),
    (["-c", "demo", "--port", "70000"], "--port 70000"),
    (["-c", "demo", "--max-kib", "0"], "--max-kib 0"),
    # refused at start, not when the first page connects (it would fail every page instead)
    (["-c", "demo", "--port", "0", "--generator", "no-such-kernel"], "no-such-kernel")])
def test_bad_arguments_are_exit_2_without_traceback(project_root, args, says):
    r = subprocess.run([*SHOWFACE, "serve", *args], cwd=project_root, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and says in r.stderr and "Traceback" not in r.stderr

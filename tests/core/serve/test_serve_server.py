"""The server from a Python WebSocket client: requests and replies, the stream, edits and new
stories while playing, and the safety rules (limits, loopback, origin, no file access)."""
from __future__ import annotations

import http.client
import json
import sys

import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from core.serve.protocol import KIND_AUDIO, KIND_FRAME, Limits, unpack
from core.serve.server import ShowFaceServer

DECISION = """<fml><model><event name="user" val="-1"/></model><story>
<act><talk>Good day</talk></act>
<act><excl ev_name="user"><talk ev_val="0">Hello</talk><talk ev_val="1">Goodbye</talk></excl></act>
</story></fml>"""
SHORT = "<fml><story><act><talk>One two three four five six</talk></act></story></fml>"


class Page:
    """What the page's JavaScript does, in Python: requests with ids, everything else kept."""

    def __init__(self, server, origin=None):
        self._cm = connect(f"ws://127.0.0.1:{server.port}/ws", origin=origin, max_size=None)
        self.ws = self._cm.__enter__()
        self.notices: list[dict] = []
        self.binary: list[tuple[int, int, float, bytes]] = []
        self._id = 0
        self.hello = self.next_notice("hello")

    def _take(self, timeout=30.0):
        msg = self.ws.recv(timeout=timeout)
        if isinstance(msg, bytes):
            self.binary.append(unpack(msg))
            return None
        msg = json.loads(msg)
        self.notices.append(msg)
        return msg

    def request(self, type_, **body) -> dict:
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "type": type_, **body}))
        while True:
            msg = self._take()
            if msg and msg["type"] == "reply" and msg["id"] == self._id:
                return msg

    def next_notice(self, kind: str, timeout=30.0) -> dict:
        while True:
            try:
                msg = self._take(timeout)
            except TimeoutError:
                raise AssertionError(f"no {kind!r} came; the last notices: {self.notices[-5:]}") from None
            if msg and msg["type"] == kind:
                return msg

    def close(self):
        self._cm.__exit__(None, None, None)


@pytest.fixture
def page(server):
    p = Page(server)
    yield p
    p.close()


def _frames(page, kind):
    return [b for b in page.binary if b[0] == kind]


def test_hello_names_the_character_and_the_limits(page):
    assert page.hello["character"] == "demo"
    assert page.hello["limits"]["max_fml_bytes"] == 256 * 1024


def test_story_with_event_streams_frames_and_sound_in_order(page, server):
    info = page.request("load", fml=DECISION)
    assert info["ok"] and info["result"]["pending"]["event"] == "user"
    assert page.request("play")["ok"]
    waiting = page.next_notice("waiting")
    assert waiting["event"] == "user"
    session = next(iter(server.sessions))
    said = []
    session.player.on_frame(lambda f: said.extend(t.text for t in f.state.talks))
    assert page.request("event", name="user", value=1)["ok"]
    end = page.next_notice("end")
    assert "Goodbye" in said and "Hello" not in said
    audio, video = _frames(page, KIND_AUDIO), _frames(page, KIND_FRAME)
    n = end["shown"] + end["dropped"]
    assert [a[1] for a in audio] == list(range(n))
    assert {len(a[3]) for a in audio} == {2 * 882}           # s16 mono, one frame of 22050/25
    assert [v[1] for v in video] == sorted({v[1] for v in video}) and len(video) == end["shown"]
    assert all(v[3][:2] == b"\xff\xd8" for v in video)       # JPEG
    assert server.bytes_sent >= sum(len(v[3]) for v in video)


def test_bad_fml_gets_its_position_and_the_server_goes_on(page):
    bad = page.request("load", fml="<fml><story><act><talk>Hi</talk></act>\n<act><smile/></act>")
    assert not bad["ok"] and bad["error"].startswith("<page>:")
    named = page.request("load", fml="<fml><story><act><smile/></act></story></fml>", name="mine.fml")
    assert named["error"].startswith("mine.fml:1:") and "<smile>" in named["error"]
    for message in ("not json", json.dumps([1]), json.dumps({"type": "format-disk"})):
        page.ws.send(message)
        assert not page.next_notice("reply")["ok"]
    page.ws.send(b"\x00\x01")
    assert "JSON text" in page.next_notice("reply")["error"]
    assert not page.request("seek", ms="soon")["ok"]
    assert not page.request("event", name="user", value=1)["ok"]     # nothing loaded
    assert not page.request("load", fml=SHORT, name="../../etc/passwd")["ok"]
    assert page.request("load", fml=SHORT)["ok"]
    assert page.request("play")["ok"]
    assert page.next_notice("end")["shown"] > 5


def test_size_limit(page, server):
    big = SHORT.replace("One two", "One two " * 40000)
    reply = page.request("load", fml=big)
    assert not reply["ok"] and "at most 262144" in reply["error"]
    talky = SHORT.replace("One two", "One two " * 3000)
    reply = page.request("load", fml=talky)
    assert not reply["ok"] and "characters to speak" in reply["error"]
    page.ws.send(json.dumps({"id": 99, "type": "load", "fml": "x" * (server.limits.max_message_bytes + 1)}))
    with pytest.raises(ConnectionClosed) as closed:
        page.next_notice("reply")
    assert closed.value.rcvd.code == 1009                   # message too big
    again = Page(server)                                    # still serving
    assert again.request("load", fml=SHORT)["ok"]
    again.close()


def test_rate_limit(demo):
    with ShowFaceServer(demo, port=0, size=32, limits=Limits(rate=1.0, burst=5.0)) as server:
        page = Page(server)
        for i in range(60):
            page.ws.send(json.dumps({"id": i, "type": "stop"}))
        replies = [page.next_notice("reply") for _ in range(60)]
        refused = [r for r in replies if not r["ok"]]
        assert len(refused) >= 40 and "too many requests" in refused[0]["error"]
        page.close()


def test_edit_and_new_story_while_playing(page, server):
    doc = page.request("load", fml=SHORT)["result"]
    assert page.request("play")["ok"]
    while len(_frames(page, KIND_FRAME)) < 3:
        page._take()
    edit = page.request("edit", path="/fml/story/act/talk", text="One two three four five six "
                        "seven eight nine ten eleven twelve")
    assert edit["ok"] and edit["result"]["duration_ms"] > doc["duration_ms"] + 500
    assert not page.request("edit", path="/fml/story/act/talk", attribute="colour", value="red")["ok"]
    at = _frames(page, KIND_FRAME)[-1][2]
    again = page.request("load", fml=DECISION.replace('val="-1"', 'val="1"'), keep_position=True)
    assert again["ok"]
    n = len(page.binary)
    page.next_notice("end")
    later = [v[2] for v in page.binary[n:] if v[0] == KIND_FRAME]
    assert later and min(later) >= at                       # it went on from where it was


def test_never_opens_files_a_story_names(page, tmp_path):
    secret = tmp_path / "secret.jpg"
    secret.write_bytes(b"not for the page")
    opened: list[str] = []
    watching = [True]

    def hook(event, args):
        if watching[0] and event == "open" and args and isinstance(args[0], (str, bytes)):
            opened.append(str(args[0]))
    sys.addaudithook(hook)   # audit hooks cannot be removed: this one is switched off below
    try:
        story = f'<fml><model><img src="{secret}" type="front"/></model>' \
                '<story><act><talk>Hi</talk></act></story></fml>'
        assert page.request("load", fml=story)["ok"]
        assert page.request("play")["ok"]
        page.next_notice("end")
        as_path = page.request("load", fml=str(secret))     # a path is not FML text
        assert not as_path["ok"] and "malformed XML" in as_path["error"]
    finally:
        watching[0] = False
    assert not [p for p in opened if "secret" in p]


def test_only_loopback_host_and_same_origin(server):
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    conn.request("GET", "/")
    r = conn.getresponse()
    assert r.status == 200 and r.getheader("Content-Type").startswith("text/html")
    assert '<script src="showface.js">' in r.read().decode()
    assert "default-src 'self'" in r.getheader("Content-Security-Policy")
    for path, status in (("/showface.js", 200), ("/page.js", 200), ("/player.css", 200), ("/../core/paths.py", 404),
                         ("/etc/passwd", 404), ("/static/player.html", 404)):
        conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
        conn.request("GET", path)
        assert conn.getresponse().status == status, path
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    conn.request("GET", "/", headers={"Host": f"attacker.example:{server.port}"})
    assert conn.getresponse().status == 421                 # DNS rebinding refused
    with pytest.raises(InvalidStatus) as refused:
        Page(server, origin="http://attacker.example")
    assert refused.value.response.status_code == 403
    same = Page(server, origin=f"http://127.0.0.1:{server.port}")
    assert same.hello["type"] == "hello"
    same.close()


def test_session_limit(demo):
    with ShowFaceServer(demo, port=0, size=32, limits=Limits(max_sessions=1)) as server:
        first = Page(server)
        with connect(f"ws://127.0.0.1:{server.port}/ws") as second:
            assert "at most 1 pages" in json.loads(second.recv(timeout=10))["message"]
            with pytest.raises(ConnectionClosed):
                second.recv(timeout=10)
        assert first.request("load", fml=SHORT)["ok"]
        first.close()


def test_other_sites_only_when_allowed(demo):
    with ShowFaceServer(demo, port=0, size=32, allow_origins=("http://app.example/",)) as server:
        page = Page(server, origin="http://app.example")
        assert page.request("load", fml=SHORT)["ok"]
        page.close()
        with pytest.raises(InvalidStatus):
            Page(server, origin="http://other.example")


@pytest.mark.parametrize("origin", ["example.org", "*", "https://example.org/page.html",
                                    "ftp://example.org", "https://"])
def test_an_origin_that_could_never_match_is_refused(demo, origin):
    """A browser sends "https://example.org": a bare host, a path or "*" would silently
    refuse the very page the user meant to allow."""
    from core.errors import ShowFaceError
    with pytest.raises(ShowFaceError, match="--allow-origin"):
        ShowFaceServer(demo, port=0, size=32, allow_origins=(origin,))


def test_append_acts_while_playing(page):
    assert page.request("load", fml=DECISION)["ok"]
    assert page.request("play")["ok"]
    page.next_notice("waiting")
    assert page.request("event", name="user", value=1)["ok"]
    before = page.request("append", fml='<act><talk>And one more thing.</talk></act>')
    assert before["ok"], before
    n = len(page.binary)
    end = page.next_notice("end")
    frames = end["shown"] + end["dropped"]
    assert frames == round(before["result"]["duration_ms"] * 25 / 1000)
    assert [a[1] for a in page.binary[n:] if a[0] == KIND_AUDIO][-1] == frames - 1
    bad = page.request("append", fml='<act><talk>ok</talk></act>\n<act><smile/></act>')
    assert not bad["ok"] and bad["error"].startswith("<append>:2:")
    sneaky = page.request("append", fml='</story><model><img src="x.jpg"/></model><story>')
    assert not sneaky["ok"] and "<act> elements only" in sneaky["error"]
    assert not page.request("append", fml="")["ok"]

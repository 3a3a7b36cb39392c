"""The page in headless Chromium: load a story through the JavaScript API, answer its event,
and get frames and sound in order; bad FML shows its position in the page and the server goes
on serving. Chromium talks to 127.0.0.1 only."""
from __future__ import annotations

import json

import pytest

from core.render.player import Player
from headless_chromium import CHROMIUM, Chromium

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(),
    reason=f"{CHROMIUM} not found: install Debian's chromium package (apt-get install -y chromium)")

STORY = """<fml><model><event name="user" val="-1"/></model><story>
<act><talk>Good day</talk></act>
<act><excl ev_name="user"><talk ev_val="0">No.</talk>
<par ev_val="1"><talk>Here you are, and have a very nice day.</talk>
<expr type="smile" val="90"/></par></excl></act></story></fml>"""
BAD = "<fml><story><act><talk>Hi</talk></act>\n<act><smile/></act></story></fml>"
AFTER = "<fml><story><act><talk>Still here</talk></act></story></fml>"

SCENARIO = """(async () => {
  const p = window.sfPlayer, $ = (id) => document.getElementById(id);
  const until = (cond) => new Promise((ok) => { const t = setInterval(() => {
      if (cond()) { clearInterval(t); ok(); } }, 20); });
  await p.ready;
  const seen = [];
  p.on("frame", (e) => seen.push(["v", e.detail.index, e.detail.bytes]));
  p.on("audio", (e) => seen.push(["a", e.detail.index, e.detail.samples, e.detail.level]));
  const info = await p.load(STORY);
  const waiting = p.once("waiting"), ended = p.once("end");
  await p.play();
  const wait = await waiting;
  await until(() => seen.filter((s) => s[0] === "v").length > wait.at_ms / 40 + 8);
  const set = await p.setEvent("user", 1);
  const end = await ended;
  const stats = {...p.stats, fps: p.fps}, first = seen.slice();
  await new Promise((ok) => setTimeout(ok, 300));   // the last frame is drawn `lead` later
  const img = $("face").getContext("2d").getImageData(0, 0, $("face").width, $("face").height).data;
  const shades = new Set();
  for (let i = 0; i < img.length; i += 97) shades.add(img[i]);
  // bad FML through the page's own controls: the error shows in the page
  $("fml").value = BAD; $("load").click();
  await until(() => $("error").textContent !== "");
  const errorText = $("error").textContent;
  // from an address: the browser fetches, the server gets text (here not FML at all)
  const viaUrl = await p.loadFrom("/showface.js").then(() => "loaded", (e) => e.message);
  // and the server keeps serving: load and play through the buttons
  $("fml").value = AFTER;
  const again = p.once("end");
  $("load").click();
  await p.once("loaded");
  $("play").click();
  const end2 = await again;
  return {info, wait, set, end, stats, seen: first, errorText, viaUrl, errorAfter: $("error").textContent,
          end2, shades: shades.size, audioState: p.audioState,
          status: $("status").textContent};
})()"""


@pytest.fixture
def browser(tmp_path):
    chromium = Chromium(tmp_path / "profile")
    yield chromium
    chromium.close()


def test_page_plays_a_story_with_an_event(server, browser, demo):
    browser.open(server.url)
    script = SCENARIO.replace("STORY", json.dumps(STORY)).replace("BAD", json.dumps(BAD)) \
                     .replace("AFTER", json.dumps(AFTER))
    r = browser.evaluate(script, timeout=80)
    fps, info = r["info"]["fps"], r["info"]
    assert info["pending"]["event"] == "user" and info["events"] == ["user"]

    video = [s for s in r["seen"] if s[0] == "v"]
    audio = [s for s in r["seen"] if s[0] == "a"]
    total = r["end"]["shown"] + r["end"]["dropped"]
    # sound: every block, in order, one frame long (eq. 5.1); frames: in order, each after its sound
    assert [a[1] for a in audio][:total] == list(range(total))
    assert {a[2] for a in audio} == {info["sample_rate"] // fps}
    assert [v[1] for v in video] == sorted({v[1] for v in video})
    assert len(video) == r["end"]["shown"] and r["stats"]["outOfOrder"] == 0
    order = {(s[0], s[1]): k for k, s in enumerate(r["seen"])}
    assert all(order[("a", v[1])] < order[("v", v[1])] for v in video)
    assert all(v[2] > 500 for v in video)                    # real JPEGs

    # the branch: after the event the stream lasts as long as branch 1 says, speaking
    set_frame = round(r["set"]["position_ms"] * fps / 1000)
    branch = _branch_frames(demo, fps)
    after = total - set_frame
    assert abs(after - branch["1"]) <= 3 < abs(after - branch["0"])
    waiting_blocks = [a for a in audio if a[1] < set_frame and a[1] * 1000 / fps > r["wait"]["at_ms"]]
    assert waiting_blocks and max(a[3] for a in waiting_blocks) < 1e-3       # idling: silence
    assert max(a[3] for a in audio if a[1] > set_frame) > 0.01              # then speech

    assert r["shades"] > 10                                  # the canvas shows a face
    assert r["errorText"].startswith("<page>:2:6:") and "<smile>" in r["errorText"]
    assert r["viaUrl"].startswith("<page>:1:1: malformed XML")
    assert r["errorAfter"] == "" and r["end2"]["shown"] > 5
    assert not browser.console_errors()
    rate = r["stats"]["fps"]
    assert rate > 0
    print(f"\nframes delivered to the page: {rate:.1f} fps (story {fps} fps), "
          f"{r['stats']['frameBytes'] + r['stats']['audioBytes']} bytes, audio {r['audioState']}")


def _branch_frames(demo, fps) -> dict[str, int]:
    """Frames each branch of STORY takes, from where its excl starts (core's own timeline)."""
    p = Player(demo, size=32, sound=False)
    p.load(STORY)
    start = round(p.pending["at_ms"] * fps / 1000)
    frames = {}
    for value in ("0", "1"):
        p.load(STORY, events={"user": value})
        frames[value] = p.program.frame_count - start
    p.close()
    return frames

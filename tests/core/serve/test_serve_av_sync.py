"""Pictures on the sound's clock in headless Chromium: the page draws each frame when the sound
of its story time is heard (AudioContext time of its scheduled block), so network jitter does
not move pictures against sound; the first version's fixed delay after arrival is measured in
the same run for comparison. Without sound, a steady wall clock. Pause, seek and stop start a
new mapping.

Headless Chromium here has no sound card: it falls back to a fake audio output whose clock runs
in real time; `--autoplay-policy=no-user-gesture-required` lets a context run without a click
(without it the context stays "suspended") and `--disable-audio-output` makes every machine use
the fake output (headless_chromium.FLAGS)."""
from __future__ import annotations

import json

import pytest

from headless_chromium import CHROMIUM, Chromium

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(),
    reason=f"{CHROMIUM} not found: install Debian's chromium package (apt-get install -y chromium)")

FRAME_MS = 40.0          # one frame at the demo story's 25 fps
JITTER_MS = 60           # messages held 0..60 ms at the page, in order (less than the 80 ms lead)

# Plays the loaded story once from the start in `mode` and returns what the page measured:
# every "present" (a frame drawn: its clock, due time, offset) with the start of its own sound
# block as scheduled when it was drawn, and the player's stats.
PLAY = """(async (mode) => {
  const p = window.sfPlayer;
  await p.ready;
  if (!p.info) await p.load(STORY);
  await p.stop();
  p.sync = mode.sync; p.sound = mode.sound; p.simulateJitter(mode.jitter, mode.seed, {stallMs: mode.stall, stallEvery: 1000});
  if (mode.adaptive !== null) p.adaptive = mode.adaptive;     // starts again from `lead`
  p.resetStats();
  const frames = [], starts = {}, presents = [], leads = [];
  let received = 0, paused = false, last = null, gaps = [], pads = [];
  const onFrame = () => { received += 1; };
  const onAudio = (e) => {          // a gap: a block came too late to follow the last one
    const d = e.detail;
    // a silence put before a quiet block on purpose (adaptive lead) is kept apart
    // (d.start is where the block's first sample maps to: a skipped start plays from start + trim)
    if (last !== null && d.start !== null && Math.abs(d.start + d.trim - last.end) > 1e-4)
      (d.pad > 0 ? pads : gaps).push([d.index, Math.round((d.start + d.trim - last.end) * 1000),
                                      d.level]);
    if (d.start !== null) last = {end: d.start + d.samples / p.info.sample_rate};
    starts[d.index] = d.start;
    leads.push(d.lead);
  };
  const onPresent = (e) => presents.push({...e.detail, block_start: starts[e.detail.index] ?? null});
  p.addEventListener("frame", onFrame); p.addEventListener("audio", onAudio);
  p.addEventListener("present", onPresent);
  const until = (cond) => new Promise((ok) => { const t = setInterval(() => {
      if (cond()) { clearInterval(t); ok(); } }, 10); });
  const ended = p.once("end");
  await p.play();
  if (mode.pauseAt) {              // pause for a while, then go on
    await until(() => presents.length >= mode.pauseAt);
    await p.pause();
    await new Promise((ok) => setTimeout(ok, 500));
    paused = presents.length;
    await p.play();
  }
  await ended;
  await new Promise((ok) => setTimeout(ok, 400));      // the last frames are drawn after `end`
  for (const [n, f] of [["frame", onFrame], ["audio", onAudio], ["present", onPresent]])
    p.removeEventListener(n, f);
  p.simulateJitter(0);
  const s = p.stats;
  return {presents, received, paused, gaps, pads, leads, drawn: s.drawn, dropped: s.dropped,
          early: s.early, mean: s.offsetMean, max: s.offsetMax, offsets: s.offsets.length,
          fps: p.drawnFps, audioState: p.audioState, clock: p.clock,
          stats: {gaps: s.gaps, gapMs: s.gapMs, padMs: s.padMs, trimMs: s.trimMs, lead: s.lead,
                  leadMax: s.leadMax}};
})"""


@pytest.fixture
def browser(tmp_path):
    chromium = Chromium(tmp_path / "profile")
    yield chromium
    chromium.close()


def _play(browser, story: str, **mode) -> dict:
    mode = {"sync": "clock", "sound": True, "jitter": 0, "pauseAt": 0, "seed": 7, "adaptive": None, "stall": 0,
            **mode}
    script = "(" + PLAY.replace("STORY", json.dumps(story)) + ")(" + json.dumps(mode) + ")"
    return browser.evaluate(script, timeout=120)


def _summary(r: dict) -> dict:
    offs = [p["offset_ms"] for p in r["presents"]]
    return {"drawn": r["drawn"], "dropped": r["dropped"], "fps": round(r["fps"], 2),
            "sound_gaps": len(r["gaps"]), "gaps": r["gaps"],
            "mean": round(sum(offs) / len(offs), 1), "max": round(max(map(abs, offs)), 1),
            "min": round(min(offs), 1), "spread": round(max(offs) - min(offs), 1),
            "within": sum(abs(o) <= FRAME_MS for o in offs) / len(offs)}


def test_headless_audio_context_runs(server, browser):
    browser.open(server.url)
    r = browser.evaluate("""(async () => {
      const ctx = new AudioContext({sampleRate: 22050});
      const t0 = ctx.currentTime, w0 = performance.now();
      await new Promise((ok) => setTimeout(ok, 400));
      const r = {state: ctx.state, advanced: ctx.currentTime - t0, wall: (performance.now() - w0) / 1000,
                 stamp: ctx.getOutputTimestamp(), output: ctx.outputLatency, base: ctx.baseLatency};
      await ctx.close();
      return r;
    })()""")
    assert r["state"] == "running"
    assert 0.5 * r["wall"] < r["advanced"] < 2 * r["wall"]     # the fake output keeps real time
    assert r["stamp"]["performanceTime"] > 0 and r["stamp"]["contextTime"] > 0
    print(f"\nheadless AudioContext: {r['state']}, {r['advanced']:.3f} s in {r['wall']:.3f} s, "
          f"outputLatency {r['output']}, baseLatency {r['base']:.4f}")


def test_frames_are_drawn_on_the_audio_clock_despite_jitter(server, browser, assets):
    story = (assets / "stories" / "demo.fml").read_text(encoding="utf-8")
    browser.open(server.url)
    runs = {"clock": _play(browser, story),
            "clock+jitter": _play(browser, story, jitter=JITTER_MS),
            "delay+jitter": _play(browser, story, sync="delay", jitter=JITTER_MS)}
    report = {name: _summary(r) for name, r in runs.items()}
    print("\n" + "\n".join(f"{name:>13}: {s}" for name, s in report.items()))

    for name in ("clock", "clock+jitter"):
        r, s = runs[name], report[name]
        assert r["audioState"] == "running" and r["clock"] == "audio"
        assert {p["clock"] for p in r["presents"]} == {"audio"}
        # each frame is due when its own sound block starts (the block that carries its time)
        assert all(p["due_ms"] == pytest.approx(p["block_start"] * 1000, abs=1e-6)
                   for p in r["presents"])
        assert r["early"] == 0 and s["min"] >= 0                   # none drawn before due
        assert s["within"] >= 0.95                                  # within a frame of its sound
        assert r["drawn"] + r["dropped"] == r["received"]           # every frame drawn or dropped
        assert r["offsets"] == r["drawn"] == len(r["presents"])
        assert r["drawn"] > 0.8 * r["received"]
    # the fixed delay, same jitter, same run: pictures wander against the sound
    old, new = report["delay+jitter"], report["clock+jitter"]
    assert old["within"] < 0.95 <= new["within"]
    assert old["spread"] > FRAME_MS >= new["spread"]
    assert runs["delay+jitter"]["early"] > 0


def test_without_sound_frames_follow_a_steady_clock_and_pause_restarts_it(server, browser, assets):
    story = (assets / "stories" / "demo.fml").read_text(encoding="utf-8")
    browser.open(server.url)
    r = _play(browser, story, sound=False, jitter=JITTER_MS, pauseAt=40)
    s = _summary(r)
    print(f"\n   wall+jitter (paused at frame 40 for 0.5 s): {s}")
    assert r["clock"] == "wall" and {p["clock"] for p in r["presents"]} == {"wall"}
    assert r["early"] == 0 and s["within"] >= 0.95
    assert r["drawn"] + r["dropped"] == r["received"]
    # steady: due times advance exactly with story time, before and after the pause
    for part in (r["presents"][:r["paused"]], r["presents"][r["paused"] + 2:]):
        first = part[0]
        assert all(p["due_ms"] - first["due_ms"] == pytest.approx(p["t_ms"] - first["t_ms"], abs=1e-6)
                   for p in part)
    before, after = r["presents"][r["paused"] - 1], r["presents"][-1]
    gap = (after["due_ms"] - before["due_ms"]) - (after["t_ms"] - before["t_ms"])
    assert gap > 400                                  # the clock stood still during the pause


SEEK = """(async () => {
  const p = window.sfPlayer;
  await p.ready;
  p.sync = "clock"; p.sound = true; p.resetStats();
  await p.load(STORY);
  const starts = {}, presents = [];
  p.on("audio", (e) => { starts[e.detail.index] = e.detail.start; });
  p.on("present", (e) => presents.push({...e.detail, block_start: starts[e.detail.index] ?? null}));
  const until = (cond) => new Promise((ok) => { const t = setInterval(() => {
      if (cond()) { clearInterval(t); ok(); } }, 10); });
  await p.play();
  await until(() => presents.length >= 40);
  const seekAt = presents.length;
  await p.seek(400);                                   // back to frame 10
  await until(() => presents.length >= seekAt + 30);
  await p.stop();
  const stopAt = presents.length;
  await new Promise((ok) => setTimeout(ok, 400));
  return {presents, seekAt, stopAt, after: presents.length, dropped: p.stats.dropped};
})()"""


def test_seek_back_and_stop_start_a_new_mapping(server, browser, assets):
    story = (assets / "stories" / "demo.fml").read_text(encoding="utf-8")
    browser.open(server.url)
    r = browser.evaluate(SEEK.replace("STORY", json.dumps(story)), timeout=120)
    before, after = r["presents"][:r["seekAt"]], r["presents"][r["seekAt"]:r["stopAt"]]
    # frames from the seek point are drawn again (the old stream's position does not hide them),
    # each on its new sound block, within a frame of it
    assert min(p["index"] for p in after) <= 12 < before[-1]["index"]
    assert all(p["due_ms"] == pytest.approx(p["block_start"] * 1000, abs=1e-6) for p in after)
    assert all(0 <= p["offset_ms"] for p in r["presents"])
    offsets = [p["offset_ms"] for p in after]
    assert sum(o <= FRAME_MS for o in offsets) >= 0.95 * len(offsets)
    assert r["after"] == r["stopAt"]                   # nothing is drawn after stop


QUIET = 0.004            # showface.js QUIET: silence may be put only before blocks this quiet
# jitter larger than the 80 ms starting lead: per-message holds of 0..150 ms, and stalls of
# 100..200 ms about once a second over 0..40 ms holds (a server or page under load)
LATE_NETWORKS = [("jitter 0-150 ms", {"jitter": 150, "seed": 3}),
                 ("stalls 100-200 ms", {"jitter": 40, "stall": 200, "seed": 3})]


def _check_on_the_audio_clock(r: dict) -> None:
    s = _summary(r)
    assert r["clock"] == "audio" and {p["clock"] for p in r["presents"]} == {"audio"}
    assert all(p["due_ms"] == pytest.approx(p["block_start"] * 1000, abs=1e-6) for p in r["presents"])
    assert r["early"] == 0 and s["within"] >= 0.95
    assert r["drawn"] + r["dropped"] == r["received"]
    assert r["stats"]["gaps"] == len(r["gaps"])          # the page's count is the measured one


def test_adaptive_lead_leaves_far_fewer_sound_gaps_than_the_fixed_one(server, browser, assets):
    story = (assets / "stories" / "demo.fml").read_text(encoding="utf-8")
    browser.open(server.url)
    totals = {False: [0, 0.0], True: [0, 0.0]}
    for name, net in LATE_NETWORKS:
        for adaptive in (False, True):
            r = _play(browser, story, adaptive=adaptive, **net)
            st = r["stats"]
            print(f"\n{name} seed {net['seed']} {'adaptive' if adaptive else 'fixed'}: "
                  f"{st['gaps']} gaps {st['gapMs']:.0f} ms {[g[1] for g in r['gaps']]}, lead "
                  f"{st['lead']:.0f} ms (max {st['leadMax']:.0f}), silence put in {st['padMs']:.0f} ms, "
                  f"skipped {st['trimMs']:.0f} ms; {_summary(r)['within']:.0%} within a frame")
            _check_on_the_audio_clock(r)
            totals[adaptive][0] += st["gaps"]
            totals[adaptive][1] += st["gapMs"]
            if adaptive:
                assert 80 <= st["leadMax"] <= 300 + 1e-6      # bounded by maxLead
                assert all(level < QUIET for _i, _ms, level in r["pads"])   # silence into silence
            else:
                assert st["lead"] == st["leadMax"] == 80 and not r["pads"] and st["trimMs"] == 0
    print(f"\nall: fixed lead {totals[False][0]} gaps {totals[False][1]:.0f} ms, "
          f"adaptive {totals[True][0]} gaps {totals[True][1]:.0f} ms")
    assert totals[False][0] >= 4                              # the fixed lead does gap here
    assert totals[True][0] <= totals[False][0] / 3
    # then a steady stream: the lead learned is given back slowly, without a gap
    r = _play(browser, story)
    _check_on_the_audio_clock(r)
    print(f"\nsteady after: lead {1000 * r['leads'][0]:.0f} -> {1000 * r['leads'][-1]:.0f} ms, "
          f"skipped {r['stats']['trimMs']:.0f} ms, {r['stats']['gaps']} gaps")
    assert r["stats"]["gaps"] == 0 and r["stats"]["trimMs"] > 0
    assert 0.08 <= r["leads"][-1] < r["leads"][0] - 0.03

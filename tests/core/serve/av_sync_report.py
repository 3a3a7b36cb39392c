"""Measure how the page keeps pictures with the sound, at a picture size, in every mode:

    python tests/core/serve/av_sync_report.py --size 256 [--jitter 60] [--stall 200]

Starts `showface serve`'s server on loopback with the demo character, plays the demo story in
headless Chromium once per mode (audio clock with the adaptive and the fixed sound lead, the
first version's fixed delay, the wall clock without sound; without and with simulated jitter,
and with stalls) and prints a Markdown table of what the page
measured (docs/bandwidth.md has one). The scenario is the test's (test_serve_av_sync.PLAY).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from headless_chromium import Chromium  # noqa: E402
from test_serve_av_sync import FRAME_MS, _play, _summary  # noqa: E402

MODES = [("audio clock, adaptive lead", {"adaptive": True}),
         ("audio clock, fixed 80 ms lead", {"adaptive": False}),
         ("fixed delay (old)", {"sync": "delay", "adaptive": False}),
         ("wall clock, no sound", {"sound": False})]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--jitter", type=int, default=60, help="largest hold of a message, ms")
    ap.add_argument("--stall", type=int, default=200,
                    help="longest stall (about once a second, over 0-40 ms holds), ms")
    args = ap.parse_args()
    from core.character import load_character
    from core.paths import ASSETS
    from core.serve.server import ShowFaceServer
    story = (ASSETS / "stories" / "demo.fml").read_text(encoding="utf-8")
    print(f"| mode | jitter | drawn / dropped | fps drawn | offset mean | max abs | min | spread "
          f"| within {FRAME_MS:.0f} ms | sound gaps | lead max |\n|---|---|---|---|---|---|---|---|---|---|---|")
    with ShowFaceServer(load_character("demo"), port=0, size=args.size) as server, \
            tempfile.TemporaryDirectory() as tmp:
        browser = Chromium(Path(tmp) / "profile")
        try:
            browser.open(server.url)
            for name, mode in MODES:
                for net, jitter, stall in (("0 ms", 0, 0), (f"0–{args.jitter} ms", args.jitter, 0),
                                           (f"stalls ≤ {args.stall} ms", 40, args.stall)):
                    r = _play(browser, story, jitter=jitter, stall=stall, **mode)
                    s, st = _summary(r), r["stats"]
                    lead = f"{st['leadMax']:.0f} ms" if mode.get("sound", True) else "–"
                    print(f"| {name} | {net} | {s['drawn']} / {s['dropped']} | {s['fps']:.2f} "
                          f"| {s['mean']:+.1f} ms | {s['max']:.1f} ms | {s['min']:+.1f} ms "
                          f"| {s['spread']:.1f} ms | {100 * s['within']:.0f}% "
                          f"| {st['gaps']} ({st['gapMs']:.0f} ms) | {lead} |", flush=True)
        finally:
            browser.close()


if __name__ == "__main__":
    main()

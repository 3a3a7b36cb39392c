"""Measure how the page keeps pictures with the sound, at a picture size, in every mode:

    python tests/core/serve/av_sync_report.py --size 256 [--jitter 60]

Starts `showface serve`'s server on loopback with the demo character, plays the demo story in
headless Chromium once per mode (audio clock, the first version's fixed delay, the wall clock
without sound; without and with simulated jitter) and prints a Markdown table of what the page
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

MODES = [("audio clock", {}), ("fixed delay (old)", {"sync": "delay"}),
         ("wall clock, no sound", {"sound": False})]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--jitter", type=int, default=60, help="largest hold of a message, ms")
    args = ap.parse_args()
    from core.character import load_character
    from core.paths import ASSETS
    from core.serve.server import ShowFaceServer
    story = (ASSETS / "stories" / "demo.fml").read_text(encoding="utf-8")
    print(f"| mode | jitter | drawn / dropped | fps drawn | offset mean | max abs | min | spread "
          f"| within {FRAME_MS:.0f} ms | sound gaps |\n|---|---|---|---|---|---|---|---|---|---|")
    with ShowFaceServer(load_character("demo"), port=0, size=args.size) as server, \
            tempfile.TemporaryDirectory() as tmp:
        browser = Chromium(Path(tmp) / "profile")
        try:
            browser.open(server.url)
            for name, mode in MODES:
                for jitter in (0, args.jitter):
                    s = _summary(_play(browser, story, jitter=jitter, **mode))
                    print(f"| {name} | 0–{jitter} ms | {s['drawn']} / {s['dropped']} | {s['fps']:.2f} "
                          f"| {s['mean']:+.1f} ms | {s['max']:.1f} ms | {s['min']:+.1f} ms "
                          f"| {s['spread']:.1f} ms | {100 * s['within']:.0f}% | {s['sound_gaps']} |", flush=True)
        finally:
            browser.close()


if __name__ == "__main__":
    main()

"""`showface bench speech`: synthesis speed as a multiple of real time (seconds of speech made
per second of computing) for the eSpeak voice and a diphone voice, in one run.

The diphone voice is built from GRID s1 clips when ../shared/data is there, else from eSpeak
renderings at another pitch and rate; it speaks sentences it was not built from."""
from __future__ import annotations

import time

SENTENCES = ["bin green with h nine soon", "place red by s three again",
             "set white at u one now", "lay blue in b four please"]


def _diphone_voice(quick: bool):
    from core.paths import shared_data  # noqa: PLC0415
    from core.speech.diphone.bank import build_bank  # noqa: PLC0415
    from core.speech.diphone.grid import load_grid_clip  # noqa: PLC0415
    from core.speech.diphone.voice import DiphoneVoice  # noqa: PLC0415
    from core.speech.espeak import EspeakVoice  # noqa: PLC0415

    grid = shared_data() / "grid_s1"
    if grid.is_dir():
        clips = ["bgah1s", "bgaa9a", "bris4p", "bbbs5s", "bwwu3a", "bbwg3a", "bbaf2n", "bbbm1s"]
        recs, source = [load_grid_clip(grid, c) for c in clips[:4 if quick else 8]], "grid_s1"
    else:
        texts = ["the quick brown fox jumps over the lazy dog", "place red by s three again soon"]
        recs, source = [], "espeak renderings"
        for t in texts:
            u = EspeakVoice("en-us", rate=150, pitch=70).synthesize(t)
            recs.append((u.audio, u.sample_rate, t))
    t0 = time.perf_counter()
    bank = build_bank(recs, name="bench")
    return DiphoneVoice(bank), source, time.perf_counter() - t0, len(recs)


def _speed(voice, sentences, repeats: int) -> float:
    voice.synthesize(sentences[0])  # warm up
    made, spent = 0.0, 0.0
    for _ in range(repeats):
        for s in sentences:
            t0 = time.perf_counter()
            u = voice.synthesize(s)
            spent += time.perf_counter() - t0
            made += u.duration_ms / 1000.0
    return made / spent


def run(quick: bool = False) -> dict:
    from core.speech.espeak import EspeakVoice  # noqa: PLC0415

    repeats = 1 if quick else 5
    diphone, source, build_s, n = _diphone_voice(quick)
    espeak = EspeakVoice("en-us")
    espeak_x = _speed(espeak, SENTENCES, repeats)
    diphone_x = _speed(diphone, SENTENCES, repeats)
    return {"espeak_x_realtime": espeak_x, "diphone_x_realtime": diphone_x,
            "diphone_vs_espeak": diphone_x / espeak_x,
            "diphone_bank": f"{source}, {n} recordings, {len(diphone.bank.diphones)} diphones",
            "diphone_build_seconds": build_s, "sentences": len(SENTENCES) * repeats}

"""`showface bench render`: render speed as a multiple of real time at 256, 512 and 1024 px,
sound included (speech, FIX frames, H.264 + AAC into an MP4), against the baseline of the same
frames encoded by PyAV alone, in one run.

Per size: `x_realtime` = story seconds / seconds to make the MP4 from the resolved story with
the character loaded (speech synthesis, splitting, frames on worker threads, encoding);
`encode_only_x_realtime` = the same frames and sound, rendered beforehand, only encoded;
`setup_s` = loading the character's warp at that size (once per character and size, as a
player does). `cold_x_realtime` adds the setup, as one `showface render` run pays it.
`cpu_x_realtime` = story seconds / CPU seconds the process spent making the MP4 (all threads:
workers, x264's, the muxer): what one free core would give, less sensitive to the load of a
shared machine than the wall clock. `frame_cache_hits` = the share of frames given from the
frame cache instead of drawn (a warp each); `frames_drawn` counts the warps.
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

STORY = """<fml><model><param name="fps" val="25"/></model><story>
<act><par><talk>Hello, I am the ShowFace demo character. I can talk and smile at the same time.</talk>
<expr type="smile" val="70" begin="500" duration="2500"/>
<hdmv type="yaw" val="12" begin="1s" duration="2s"/></par></act>
<act><par><talk>And I can look surprised, or nod my head while I speak to you.</talk>
<expr type="surprise" val="50" duration="1500"/><hdmv type="pitch" val="8" begin="1500" duration="1200"/></par></act>
</story></fml>"""
QUICK_STORY = """<fml><story><act><par><talk>Hello, I am ShowFace.</talk>
<expr type="smile" val="70" duration="1500"/></par></act></story></fml>"""
SIZES = (256, 512, 1024)


def _encode_only(program, generator, path: Path) -> float:
    """Seconds PyAV takes to encode the story's frames and sound, the frames made beforehand
    (in chunks, so 1024 px frames need not all be held at once)."""
    from core.render.mixer import StreamMixer
    from core.render.sinks.mp4 import Mp4Sink
    sink = Mp4Sink(path)
    sink.open(generator.width, generator.height, program.splitter.fps, program.audio.sample_rate)
    mixer = StreamMixer(program, generator, yuv=True)
    spent, n, chunk = 0.0, program.frame_count, 25
    for start in range(0, n, chunk):
        frames = list(mixer.frames(start, min(n, start + chunk)))
        t = time.perf_counter()
        for f in frames:
            sink.write(f)
        spent += time.perf_counter() - t
    t = time.perf_counter()
    sink.close()
    return spent + time.perf_counter() - t


def run(quick: bool = False) -> dict:
    from core.character import load_character
    from core.fml import parse
    from core.render.export import run_sinks
    from core.render.generators import make_generator
    from core.render.sinks.mp4 import Mp4Sink
    from core.render.speech_track import UtteranceCache
    from core.render.splitter import build_program

    character = load_character("demo")
    voice = character.voice()
    doc = parse(QUICK_STORY if quick else STORY)
    voice.synthesize("warm up")                 # load eSpeak once, outside the timings
    result: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for size in SIZES:
            t = time.perf_counter()
            gen = make_generator("fix", character, size)
            setup = time.perf_counter() - t
            t, cpu = time.perf_counter(), time.process_time()
            program = build_program(doc, UtteranceCache(voice))
            run_sinks(program, gen, [Mp4Sink(Path(tmp) / f"full{size}.mp4")])
            full, cpu = time.perf_counter() - t, time.process_time() - cpu
            drawn = gen.misses
            story_s = program.frame_count / program.splitter.fps
            encode = _encode_only(program, gen, Path(tmp) / f"enc{size}.mp4")
            result[f"{size}_x_realtime"] = story_s / full
            result[f"{size}_encode_only_x_realtime"] = story_s / encode
            result[f"{size}_pipeline_vs_encode_only"] = full / encode
            result[f"{size}_setup_s"] = setup
            result[f"{size}_cold_x_realtime"] = story_s / (full + setup)
            result[f"{size}_cpu_x_realtime"] = story_s / cpu
            result[f"{size}_frame_cache_hits"] = 1.0 - drawn / program.frame_count
            result[f"{size}_frames_drawn"] = drawn
        result["story_s"] = story_s
        result["sound_included"] = True
        # the machine is shared: how busy it was, to read the ratios against
        result["load_average_1min"] = os.getloadavg()[0]
        result["frames"] = program.frame_count
        result["goal_512_x_realtime"] = 10.0
        result["goal_512_met"] = result["512_x_realtime"] >= 10.0
    return result

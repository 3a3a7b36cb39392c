"""`showface eval timeliness` (thesis §6.1.3.1, §6.2.5): how fast frames are made here, and how a
whole render compares with real time, with the machine described so the numbers mean something.

* fps: for each generator and output size, frames of new face states (viseme, expression and
  head turn weights all varying, so the frame cache never answers) per second of wall time,
  after one warm-up pass over the key states. The morph makes one optical flow per new key
  state (dominant viseme with the expression and head turn), so varying states cost it a flow
  a frame.
* real-time factor: wall time of rendering the demo story to MP4 (with sound) / its duration;
  below 1 is faster than real time.
"""
from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from core.eval.progress import Steps
from core.paths import ASSETS

SIZES = (256, 512, 1024)
VISEMES = ("A", "E", "i", "m", "o", "u", "v", "n")
QUICK_STORY = "<fml><story><act><talk>Hello there, I am ShowFace.</talk></act></story></fml>"


def _cpuinfo() -> dict:
    info = {"cpu": platform.processor() or platform.machine(), "mhz": None, "physical_cores": None}
    try:
        text = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return info
    cores, mhz = set(), []
    phys = core = None
    for line in text.splitlines():
        key, _, value = (s.strip() for s in line.partition(":"))
        if key == "model name" and info["cpu"] in (platform.processor(), platform.machine()):
            info["cpu"] = value
        elif key == "cpu MHz":
            mhz.append(float(value))
        elif key == "physical id":
            phys = value
        elif key == "core id":
            core = value
            cores.add((phys, core))
    info["mhz"] = round(float(np.mean(mhz)), 1) if mhz else None
    info["physical_cores"] = len(cores) or None
    return info


def machine() -> dict:
    """The CPU, cores, memory and the versions of what the numbers depend on."""
    import cv2
    m = _cpuinfo()
    try:
        kb = int(next(l.split()[1] for l in Path("/proc/meminfo").read_text().splitlines()
                      if l.startswith("MemTotal")))
        m["memory_gib"] = round(kb / 1024 ** 2, 1)
    except (OSError, StopIteration, ValueError):
        m["memory_gib"] = None
    m["logical_cpus"] = os.cpu_count()
    try:
        m["usable_cpus"] = len(os.sched_getaffinity(0))
    except AttributeError:
        m["usable_cpus"] = os.cpu_count()
    try:  # the machine may be shared: how busy it was says how far to trust the numbers
        m["load_average"] = [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        m["load_average"] = None
    m["os"] = platform.platform()
    m["python"] = platform.python_version()
    m["numpy"] = np.__version__
    m["opencv"] = cv2.__version__
    try:
        import av
        m["pyav"] = av.__version__
    except ImportError:
        m["pyav"] = None
    return m


def _states(n: int):
    from core.fml.state import FaceState
    out = []
    for k in range(n):
        ph = k / max(1, n)
        out.append(FaceState(k * 40.0, {VISEMES[k % len(VISEMES)]: 0.5 + 0.5 * np.sin(7 * ph) ** 2},
                             {"smile": 0.6 * ph}, {"yaw": 20.0 * np.sin(3 * ph)}))
    return out


def frame_rate(generator: str, size: int, frames: int, character) -> dict:
    from core.render.generators import make_generator
    t0 = time.perf_counter()
    gen = make_generator(generator, character, size)
    setup = time.perf_counter() - t0
    states = _states(frames)
    for s in states[:len(VISEMES)]:  # warm-up: key states (the morph's flows), code paths
        gen._render(s)
    t0 = time.perf_counter()
    for s in states:
        gen._render(s)  # uncached: every frame is new work
    wall = time.perf_counter() - t0
    return {"fps": frames / wall, "ms_per_frame": 1000.0 * wall / frames, "setup_s": setup,
            "width": gen.width, "height": gen.height, "frames": frames}


def real_time_factor(character, size: int, quick: bool, cancelled=None) -> dict:
    from core.render.export import render_to_file
    story = QUICK_STORY if quick else ASSETS / "stories" / "demo.fml"
    with tempfile.TemporaryDirectory(prefix="showface-timeliness-") as tmp:
        t0 = time.perf_counter()
        r = render_to_file(story, character, Path(tmp) / "demo.mp4", size=size, cancelled=cancelled)
        wall = time.perf_counter() - t0
    return {"story": "quick sentence" if quick else "assets/stories/demo.fml", "size": size,
            "frames": r.frames, "fps": r.fps, "duration_s": r.duration_ms / 1000.0,
            "wall_s": wall, "real_time_factor": wall / max(r.duration_ms / 1000.0, 1e-9),
            "width": r.width, "height": r.height}


def inputs(character) -> dict:
    """What the character needs: one photo and its FTF library (which states it holds)."""
    from core.character.ftf_library import load_library
    files = character.ftf_files()
    h, w = character.image.shape[:2]
    states = sorted(load_library(character))
    return {"character": character.name, "base_pixels": f"{w}x{h}", "ftf_files": len(files),
            "ftf_bytes": sum(f.stat().st_size for f in files), "ftf_states": states}


def run_timeliness(*, sizes=None, generators=("fix", "morph"), quick: bool = False,
                   character: str = "demo", progress=None, cancelled=None,
                   note=None) -> dict:
    from core.character import load_character
    sizes = list(sizes or ((256,) if quick else SIZES))
    frames = 10 if quick else 40
    ch = load_character(character)
    steps = Steps(len(sizes) * len(generators) + 1, progress, cancelled, note)
    fps, detail = {}, {}
    for g in generators:
        for size in sizes:
            d = frame_rate(g, size, frames, ch)
            fps.setdefault(g, {})[str(size)] = d["fps"]
            detail.setdefault(g, {})[str(size)] = d
            steps.step(f"{g} at {size}px: {d['fps']:.1f} fps")
    render_size = 256 if quick else 512
    rtf = real_time_factor(ch, render_size, quick, cancelled)
    steps.step("render")
    return {"results": {"machine": machine(), "fps": fps, "frames": detail, "render": rtf,
                        "inputs": inputs(ch), "quick": quick}}

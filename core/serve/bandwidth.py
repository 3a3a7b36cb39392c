"""The thesis's "generalized encoding" (§3.1), measured: a story's FML text against the MP4
of the same story (core.render.export) and the bytes `showface serve` streams for it.

    python -m core.serve.bandwidth assets/stories/demo.fml -c demo [--size 256]
"""
from __future__ import annotations

import argparse
import gzip
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

from core.render.export import run_sinks
from core.render.generators import make_generator
from core.render.sinks import sink_for_path
from core.render.speech_track import UtteranceCache
from core.render.splitter import build_program
from core.serve.protocol import Limits, pack_audio, pack_frame


@dataclass
class Bandwidth:
    duration_s: float
    frames: int
    size: int                 # the longer side of the frames, pixels
    fml_bytes: int            # the story as text
    fml_gzip_bytes: int
    mp4_bytes: int            # H.264 + AAC, core.render.export
    stream_bytes: int         # JPEG frames + PCM blocks, as the server sends them
    stream_video_bytes: int
    stream_audio_bytes: int

    def per_second(self, nbytes: int) -> float:
        """Bits per second for a count of bytes over the story's length."""
        return 8.0 * nbytes / self.duration_s if self.duration_s else 0.0

    def ratios(self) -> dict:
        return {"mp4_over_fml": self.mp4_bytes / self.fml_bytes,
                "stream_over_fml": self.stream_bytes / self.fml_bytes,
                "stream_over_mp4": self.stream_bytes / self.mp4_bytes}


def measure_bandwidth(fml_text: str, character, *, size: int = 256, events=None,
                      limits: Limits | None = None, workdir: str | Path | None = None) -> Bandwidth:
    """Render the story to MP4 and to the server's stream messages and count the bytes."""
    from core.fml import parse
    limits = limits or Limits()
    doc = parse(fml_text, source="<story>")
    gen = make_generator("fix", character, size)
    # one program for both: the MP4 and the stream show the very same frames and sound
    program = build_program(doc, UtteranceCache(character.voice()), events=events)
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        out = Path(tmp) / "story.mp4"
        run_sinks(program, gen, [sink_for_path(out)])
        mp4_bytes = out.stat().st_size
    video = audio = 0
    for i in range(program.frame_count):
        t = program.splitter.time_of(i)
        video += len(pack_frame(i, t, gen.render(program.splitter.state(t)), limits.jpeg_quality))
        audio += len(pack_audio(i, t, program.audio.block(i)))
    data = fml_text.encode("utf-8")
    return Bandwidth(program.splitter.duration_ms / 1000.0, program.frame_count, size, len(data),
                     len(gzip.compress(data, 9)), mp4_bytes, video + audio, video, audio)


def main(argv=None) -> int:
    from core.character import load_character
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("story")
    ap.add_argument("-c", "--character", default="demo")
    ap.add_argument("--size", type=int, default=256)
    args = ap.parse_args(argv)
    b = measure_bandwidth(Path(args.story).read_text(encoding="utf-8"),
                          load_character(args.character), size=args.size)
    for key, value in {**asdict(b), **b.ratios()}.items():
        print(f"{key:20s} {value:,.2f}" if isinstance(value, float) else f"{key:20s} {value:,}")
    for key in ("fml_bytes", "mp4_bytes", "stream_bytes"):
        print(f"{key[:-6] + ' bit/s':20s} {b.per_second(getattr(b, key)):,.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

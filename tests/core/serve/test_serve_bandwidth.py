"""The thesis's "generalized encoding" (§3.1): the FML text of a story is far smaller than the
MP4 of the same story, which is smaller than the frame-by-frame stream the server sends."""
from __future__ import annotations

from core.serve.bandwidth import measure_bandwidth
from core.speech.blocks import frame_count_ms


def test_fml_is_a_compact_encoding_of_the_animation(demo, assets, tmp_path):
    text = (assets / "stories" / "fig3-7-static.fml").read_text(encoding="utf-8")
    b = measure_bandwidth(text, demo, size=128, workdir=tmp_path)
    assert b.fml_bytes == len(text.encode("utf-8"))
    # frames that start before the story ends (not a rounding: eSpeak's length varies by a few ms)
    assert b.frames == frame_count_ms(b.duration_s * 1000, 25) and b.duration_s > 2
    assert b.fml_bytes * 50 < b.mp4_bytes            # FML bytes << MP4 bytes
    assert b.mp4_bytes < b.stream_bytes              # H.264 beats one JPEG a frame
    assert b.stream_audio_bytes == b.frames * (882 * 2 + 16)   # every frame's sound, s16
    assert b.per_second(b.fml_bytes) < 10_000 < b.per_second(b.mp4_bytes)
    assert list(tmp_path.iterdir()) == []            # the MP4 went away with its folder

"""A PNG export never replaces a folder of the user's: only a new, empty or earlier export."""
from __future__ import annotations

import os

import pytest

from core.errors import ShowFaceError
from core.render.sinks.png import PngSequenceSink


def test_a_folder_with_other_files_is_refused_and_kept(tmp_path):
    keep = tmp_path / "keep"
    keep.mkdir()
    (keep / "important.txt").write_text("mine")
    with pytest.raises(ShowFaceError, match="other files"):
        PngSequenceSink(keep).open(32, 32, 25, 22050)
    assert (keep / "important.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep"]


def test_an_earlier_export_is_replaced_with_the_usual_mode(tmp_path):
    import numpy as np

    from core.fml.state import FaceState
    from core.render.protocols import MixedFrame

    out = tmp_path / "frames"
    out.mkdir()
    (out / "frame_000000.png").write_bytes(b"old")
    sink = PngSequenceSink(out)
    sink.open(8, 8, 25, 22050)
    sink.write(MixedFrame(0, 0.0, FaceState(0.0), np.zeros((8, 8, 3), np.uint8),
                          np.zeros(882, np.float32)))
    sink.close()
    assert (out / "frame_000000.png").read_bytes()[:4] == b"\x89PNG"
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o777 & ~umask

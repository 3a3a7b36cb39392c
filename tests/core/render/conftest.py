from __future__ import annotations

import av
import numpy as np
import pytest

from core.character import load_character


@pytest.fixture(scope="session")
def demo():
    return load_character("demo")


@pytest.fixture(scope="session")
def with_profile(tmp_path_factory, assets):
    """The demo with a 'profile' photo: a brightened copy of the base, to see which one shows."""
    import json
    import shutil

    import cv2
    folder = tmp_path_factory.mktemp("profile") / "two"
    shutil.copytree(assets / "demo", folder)
    img = cv2.imread(str(folder / "astronaut.jpg"))
    cv2.imwrite(str(folder / "second.png"), np.clip(img.astype(int) + 60, 0, 255).astype(np.uint8))
    data = json.loads((folder / "character.json").read_text())
    data["profile"] = {"image": "second.png", "features": "features.json"}
    (folder / "character.json").write_text(json.dumps(data))
    return load_character(folder)


@pytest.fixture(scope="session")
def mp4():
    return read_mp4


def read_mp4(path):
    """(video frames as RGB arrays, fps, video seconds, mono audio, sample rate)."""
    with av.open(str(path)) as c:
        v = c.streams.video[0]
        fps = float(v.average_rate)
        frames = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
        vsec = float(v.duration * v.time_base)
    with av.open(str(path)) as c:
        a = c.streams.audio[0]
        sr = a.codec_context.sample_rate
        audio = np.concatenate([f.to_ndarray().reshape(-1) for f in c.decode(audio=0)])
    return frames, fps, vsec, audio.astype(np.float32), sr

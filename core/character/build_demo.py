"""Build the demo character in assets/demo: `python -m core.character.build_demo`.

Base photo: skimage.data.astronaut(), NASA's public-domain portrait of Eileen Collins (512×512).
Features: dlib's 68 landmarks mapped to the thesis's lines by core.face.detect, with its
estimates for what dlib does not see (top of the head, hair line, brow bottoms, FDP points).
FTF library: learned from real model photos in ../shared/data where a state is shown there
(core.character.demo_library: the visemes from GRID s1 frames at each viseme's peak, the smile and
head turns from IMM), the rest derived from MPEG-4 FAP semantics; README.md says which. The
builder prints each state's source and, per viseme, the lip opening measured on the GRID frames
against the learned FTF's (in eye separations).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import cv2
import numpy as np

from core.atomic import write_text_atomic
from core.character.bundle import FORMAT
from core.errors import ShowFaceError
from core.paths import ASSETS, shared_data

IMAGE = "astronaut.jpg"


def base_photo():
    import skimage.data  # noqa: PLC0415
    return skimage.data.astronaut()


def detect_features(image):
    """core.face.detect's first guess (dlib, with its estimates of what dlib does not see);
    small faces (GRID's 360×288 frames) get a second try on the image upsampled twice."""
    from core.face.detect import detect_features as detect
    image = np.ascontiguousarray(image, dtype=np.uint8)
    try:
        return detect(image)
    except ShowFaceError:
        return detect(image, upsample=2)


def build(out: Path = ASSETS / "demo", data: Path | None = None) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    image = base_photo()
    ok, jpg = cv2.imencode(".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR),
                           [cv2.IMWRITE_JPEG_QUALITY, 93])
    if not ok:  # pragma: no cover
        raise ShowFaceError("cannot encode the demo photo")
    (out / IMAGE).write_bytes(jpg.tobytes())
    features = detect_features(image)
    features.image = IMAGE
    features.save(out / "features.json")
    ftf_dir = out / "ftf"
    ftf_dir.mkdir(exist_ok=True)
    from core.character.demo_library import build_library
    summary = build_library(ftf_dir, data or shared_data())
    character = {"format": FORMAT, "name": "demo", "image": IMAGE, "features": "features.json",
                 "ftf": "ftf", "voice": "espeak:en-us",
                 "notes": "Eileen Collins, NASA portrait (public domain, via scikit-image); "
                          "see README.md for the sources of the FTF library"}
    write_text_atomic(out / "character.json", json.dumps(character, indent=1) + "\n")
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m core.character.build_demo", description=__doc__)
    p.add_argument("-o", "--out", type=Path, default=ASSETS / "demo")
    p.add_argument("--data", type=Path, default=None, help="the shared data folder")
    args = p.parse_args(argv)
    summary = build(args.out, args.data)
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

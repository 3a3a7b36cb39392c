"""The character bundle: the demo loads; every broken part is named in the error."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from core.character import load_character
from core.errors import ShowFaceError


def test_demo_character_loads(assets):
    ch = load_character("demo")
    assert ch.name == "demo"
    assert ch.image.shape == (512, 512, 3)
    assert ch.features.size == (512, 512)
    for line in ("LeftEyeTop", "RightEyeTop", "HighLipTop", "LowLipBottom", "Head", "Nose"):
        assert line in ch.features.lines
    # the eyes sit above the mouth, the subject's left eye on the image's right
    left = ch.features.lines["LeftEyeTop"].points.mean(0)
    right = ch.features.lines["RightEyeTop"].points.mean(0)
    mouth = ch.features.lines["HighLipTop"].points.mean(0)
    assert left[0] > right[0] and mouth[1] > left[1]
    assert ch.ftf_dir is not None and ch.ftf_dir.is_dir()


def test_demo_library_has_every_state_it_needs(assets):
    from core.character.ftf_library import load_library
    lib = load_library(load_character("demo"))
    needed = [f"viseme:{v}" for v in ("A", "a", "E", "e", "i", "m", "n", "o", "u", "v", "NULL")]
    needed += [f"expr:{e}" for e in ("smile", "anger", "surprise", "sadness", "fear", "disgust")]
    needed += ["head:yaw+30", "head:yaw-30"]
    assert [k for k in needed if k not in lib] == []


@pytest.fixture
def demo_copy(tmp_path, assets) -> Path:
    dst = tmp_path / "ali"
    shutil.copytree(assets / "demo", dst)
    return dst


def _edit(folder: Path, **changes):
    path = folder / "character.json"
    data = json.loads(path.read_text())
    for k, v in changes.items():
        if v is None:
            data.pop(k, None)
        else:
            data[k] = v
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("changes, words", [
    ({"image": None}, ["missing field 'image'", "character.json"]),
    ({"image": "nobody.jpg"}, ["'image'", "nobody.jpg", "not found"]),
    ({"features": "none.json"}, ["'features'", "none.json"]),
    ({"name": 3}, ["'name'", "string"]),
    ({"colour": "red"}, ["unknown field 'colour'"]),
    ({"ftf": "nowhere"}, ["'ftf'", "nowhere"]),
    ({"format": "other/1"}, ["not a character file"]),
])
def test_broken_character_names_file_and_field(demo_copy, changes, words):
    _edit(demo_copy, **changes)
    with pytest.raises(ShowFaceError) as err:
        load_character(demo_copy)
    text = str(err.value)
    for w in words:
        assert w in text
    assert "character.json" in text or "features" in text


def test_image_that_is_not_an_image(demo_copy):
    (demo_copy / "astronaut.jpg").write_bytes(b"not a jpeg")
    with pytest.raises(ShowFaceError, match="not a readable image"):
        load_character(demo_copy)


def test_features_for_another_image_size(demo_copy):
    path = demo_copy / "features.json"
    data = json.loads(path.read_text())
    data["size"] = [640, 480]
    path.write_text(json.dumps(data))
    with pytest.raises(ShowFaceError, match="640x480"):
        load_character(demo_copy)


def test_bad_json_gives_line(demo_copy):
    (demo_copy / "character.json").write_text('{"format": "showface.character/1",\n "name": }')
    with pytest.raises(ShowFaceError) as err:
        load_character(demo_copy)
    assert err.value.line == 2


def test_unknown_name_lists_bundled():
    with pytest.raises(ShowFaceError, match="bundled: .*demo"):
        load_character("no-such-character")

"""A character's FTF library uses core.face.ftf's file format (one implementation): the demo
library loads through it and saves back byte for byte, its "derived" notes included."""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from core.character import ftf_library, load_character
from core.errors import ShowFaceError
from core.face import ftf as ftf_file


@pytest.fixture(scope="module")
def demo_files(assets):
    files = sorted((assets / "demo" / "ftf").glob("*.json"))
    assert len(files) >= 19
    return files


def test_demo_library_saves_back_byte_for_byte(demo_files, tmp_path):
    notes = 0
    for path in demo_files:
        ftf, note = ftf_library.load_ftf(path)
        notes += note is not None
        out = ftf_library.save_ftf(tmp_path, ftf, note)
        assert out.name == path.name == ftf_file.file_name(ftf.state)
        assert out.read_bytes() == path.read_bytes(), path.name
    assert notes > 0   # some states were derived from FAP semantics, and say so


def test_the_format_is_core_face_ftf(demo_files, tmp_path):
    for path in demo_files:
        data = json.loads(path.read_text())
        mine, theirs = ftf_library.ftf_from_dict(data, path), ftf_file.load(path)
        assert (mine.state, mine.scaling, mine.models) == (theirs.state, theirs.scaling, theirs.models)
        for name, line in mine.mapping.lines.items():
            assert np.array_equal(line.points, theirs.mapping.lines[name].points)
        # core.face.ftf writes the same file, less the character's note
        ftf_file.save(theirs, tmp_path / path.name)
        data.pop("derived", None)
        assert (tmp_path / path.name).read_text() == json.dumps(data, separators=(",", ":")) + "\n"
        assert ftf_library.ftf_to_dict(mine) == ftf_file.to_dict(theirs)


def test_library_skips_notes_and_names_broken_files(assets, tmp_path):
    folder = tmp_path / "ali"
    shutil.copytree(assets / "demo", folder)
    (folder / "ftf" / "sources.json").write_text('{"about": "where the FTFs came from"}')
    lib = ftf_library.load_library(load_character(folder))
    assert "viseme:A" in lib and len(lib) == len(list((assets / "demo" / "ftf").glob("*.json")))
    broken = folder / "ftf" / "viseme_A.json"
    broken.write_text('{"format": "showface.ftf/1",\n "state": }')
    with pytest.raises(ShowFaceError, match="not valid JSON") as err:
        ftf_library.load_library(load_character(folder))
    assert "viseme_A.json" in str(err.value)
    data = json.loads((assets / "demo" / "ftf" / "viseme_A.json").read_text())
    data["mapping"]["lines"]["HighLipTop"]["points"] = data["mapping"]["lines"]["HighLipTop"]["points"][:2]
    broken.write_text(json.dumps(data))
    with pytest.raises(ShowFaceError, match="HighLipTop"):   # core.face.ftf's check
        ftf_library.load_library(load_character(folder))

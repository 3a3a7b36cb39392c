"""A user's JSON file that is missing, not text or not JSON gives one clear error naming it."""
from __future__ import annotations

import pytest

from core.errors import ShowFaceError
from core.jsonfile import read_json


@pytest.mark.parametrize("content, words, line", [
    (None, "features file not found", None),
    (b"\xff\xfe\x00", "not UTF-8 text", None),
    (b'{"a": 1,\n  "b": }', "not valid JSON", 2),
])
def test_bad_files_name_the_file_and_where(tmp_path, content, words, line):
    path = tmp_path / "f.json"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ShowFaceError, match=words) as err:
        read_json(path, "features file", invalid_hint="mark the features again")
    assert err.value.file == str(path) and err.value.line == line


def test_good_file_reads(tmp_path):
    (tmp_path / "f.json").write_text('{"x": [1, 2]}')
    assert read_json(tmp_path / "f.json") == {"x": [1, 2]}

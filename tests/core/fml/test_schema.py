"""The RELAX NG schema shipped in core/fml agrees with the parser on structure."""
from __future__ import annotations

import pytest
from lxml import etree

from core.fml.parser import SCHEMA_PATH, schema, secure_parser
from core.paths import ASSETS


def _valid(text: str) -> bool:
    return schema().validate(etree.fromstring(text.encode(), secure_parser()).getroottree())


def test_schema_is_a_file_in_the_package():
    assert SCHEMA_PATH.parent.name == "fml" and SCHEMA_PATH.suffix == ".rng"


def test_schema_accepts_every_bundled_story():
    for path in (ASSETS / "stories").glob("*.fml"):
        tree = etree.parse(str(path), secure_parser())
        assert schema().validate(tree), (path, schema().error_log)


@pytest.mark.parametrize("text", [
    "<fml><story><act><dance/></act></story></fml>",
    "<fml><story><act><talk speed='1'>x</talk></act></story></fml>",
    "<fml><story><act><excl><nop/></excl></act></story></fml>",
    "<fml><story><act><seq ev_name='e'/></act></story></fml>",
    "<fml><model><img/></model></fml>",
    "<fml><story><act><expr type='smile'><nop/></expr></act></story></fml>",
    "<fml><model/><model/></fml>",
])
def test_schema_rejects_what_the_parser_rejects(text):
    assert not _valid(text)


def test_schema_allows_behaviour_parameters():
    assert _valid("<fml><story><act><behaviour name='hi' who='Bob' ev_val='1'/></act></story></fml>")

"""Hostile XML: external entities are never read, entity bombs never expanded."""
from __future__ import annotations

import resource

import pytest
from lxml import etree

import core.fml as fml
from core.errors import ValidationError
from core.fml.parser import secure_parser

SECRET = "TOP-SECRET-7d1f"

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE fml [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
 <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
 <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
 <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
 <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<fml><story><act><talk>&lol9;</talk></act></story></fml>
"""


def _xxe(path) -> str:
    return (f'<?xml version="1.0"?>\n<!DOCTYPE fml [ <!ENTITY secret SYSTEM "file://{path}"> ]>\n'
            "<fml><story><act><talk>&secret;</talk></act></story></fml>")


def test_external_entity_is_refused_with_its_position(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET)
    with pytest.raises(ValidationError) as info:
        fml.parse(_xxe(secret), source="x.fml")
    text = info.value.format()
    assert text.startswith("x.fml:2:1: <!DOCTYPE> is not allowed in FML")
    assert SECRET not in text


def test_external_entity_is_not_read_even_by_the_lxml_layer(tmp_path):
    # a FIFO with no writer: opening it for reading would block, so a parser that tried to read
    # it would hang here; the secure parser must not touch it (and the front door refuses first)
    import os
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(ValidationError):
        fml.parse(_xxe(fifo))
    root = etree.fromstring(_xxe(fifo).encode(), secure_parser())   # entity left unresolved
    assert SECRET not in etree.tostring(root, encoding="unicode")
    with pytest.raises(OSError):   # still no reader on the FIFO: nobody opened it
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))


def test_external_entity_file_content_never_reaches_the_model(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET)
    root = etree.fromstring(_xxe(secret).encode(), secure_parser())
    assert SECRET not in etree.tostring(root, encoding="unicode")


def test_billion_laughs_is_refused_within_a_small_memory_bound():
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss   # KiB on Linux, a high-water mark
    with pytest.raises(ValidationError) as info:
        fml.parse(BILLION_LAUGHS, source="bomb.fml")
    grown_mib = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert info.value.problems[0].format().startswith("bomb.fml:2:1: <!DOCTYPE> is not allowed")
    assert grown_mib < 20, f"memory grew by {grown_mib:.0f} MiB"   # expanded it would be ~3 GB


def test_internal_subset_without_entities_and_entity_declarations_alone_are_refused():
    with pytest.raises(ValidationError, match="DOCTYPE"):
        fml.parse("<!DOCTYPE fml><fml/>")
    with pytest.raises(ValidationError, match="1:18: malformed XML: Entity .undeclared. not defined"):
        fml.parse("<fml>&undeclared;</fml>")


def test_a_doctype_mentioned_inside_a_comment_is_harmless():
    doc = fml.parse("<!-- no <!DOCTYPE here --><fml><story/></fml>")
    assert doc.story.children == []


def test_huge_input_is_refused_before_parsing(monkeypatch):
    from core.errors import ShowFaceError
    from core.fml import parser
    monkeypatch.setattr(parser, "MAX_BYTES", 100)
    with pytest.raises(ShowFaceError, match="larger than"):
        fml.parse("<fml>" + " " * 200 + "</fml>")

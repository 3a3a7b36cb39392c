"""An edit of one attribute keeps the rest of the author's start tag: the other attributes in
their order, quotes and line breaks; a talk's inner text (comments, CDATA) stays when only an
attribute of it changed."""
from __future__ import annotations

from core.fml import dumps, parse
from core.fml import model as m
from core.fml.edits import SetAttribute, SetTalkText

STORY = """<fml>
  <model/>
  <story>
    <act>
      <talk ev_val='x'>Hel<!-- pause -->lo <![CDATA[& you]]></talk>
      <hdmv type="0"
            begin="0"   end="1s" val="30"/>
      <seq begin='1s'>
        <expr type="smile" val="40" duration="500"/>
      </seq>
    </act>
  </story>
</fml>
"""


def _first(doc, cls):
    return next(n for n in doc.walk() if isinstance(n, cls))


def test_a_changed_value_keeps_order_quotes_and_line_breaks():
    doc = parse(STORY)
    SetAttribute(doc, _first(doc, m.Hdmv), "val", "45").do()
    text = dumps(doc)
    assert '<hdmv type="0"\n            begin="0"   end="1s" val="45"/>' in text
    assert parse(text) == doc


def test_removed_and_added_attributes():
    doc = parse(STORY)
    hdmv = _first(doc, m.Hdmv)
    SetAttribute(doc, hdmv, "begin", None).do()
    SetAttribute(doc, hdmv, "duration", "2s").do()
    SetAttribute(doc, hdmv, "end", None).do()
    text = dumps(doc)
    assert '<hdmv type="0" val="30" duration="2s"/>' in text
    assert parse(text) == doc


def test_a_container_keeps_its_quotes_and_a_value_with_specials_is_escaped():
    doc = parse(STORY)
    seq = _first(doc, m.Seq)
    SetAttribute(doc, seq, "begin", "2s").do()
    talk = _first(doc, m.Talk)
    SetAttribute(doc, talk, "ev_val", "a'b\"<&").do()
    text = dumps(doc)
    assert "<seq begin='2s'>" in text
    assert "Hel<!-- pause -->lo <![CDATA[& you]]></talk>" in text   # only its attribute changed
    again = parse(text)
    assert again == doc and _first(again, m.Talk).ev_val == "a'b\"<&"


def test_a_changed_talk_text_is_written_escaped_in_the_authors_tag():
    doc = parse(STORY)
    SetTalkText(doc, _first(doc, m.Talk), "Fish & chips <now>").do()
    text = dumps(doc)
    assert "<talk ev_val='x'>Fish &amp; chips &lt;now&gt;</talk>" in text
    assert parse(text) == doc

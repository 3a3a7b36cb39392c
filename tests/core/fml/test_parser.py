"""Parsing: every element and attribute into the model, and the bundled thesis figures."""
from __future__ import annotations

import core.fml as fml
from core.fml import model as m

FULL = """<?xml version="1.0" encoding="UTF-8"?>
<fml>
  <model>
    <character name="ali"/>
    <img src="ali.jpg" type="front"/>
    <range type="left" val="60"/>
    <param name="fps" val="30"/>
    <sound src="voices/ali"/>
    <event name="user" val="-1"/>
    <template name="hi"><seq><talk>Hello {who}</talk><hdmv type="yaw" val="30" end="3s"/></seq></template>
  </model>
  <story>
    <act>
      <par begin="10" duration="2s" end="3000" repeat="2">
        <talk begin="1" duration="2" end="3" ev_val="4">Hello   there</talk>
        <expr type="smile" val="80" begin="0" duration="1500" end="1.5s" ev_val="a"/>
        <hdmv type="pitch" val="-5" begin="1" duration="2" end="3" ev_val="b"/>
        <fap type="48" val="200" begin="1" duration="2" end="3" ev_val="c"/>
        <nop begin="1" duration="2" end="3" ev_val="d"/>
      </par>
    </act>
    <act>
      <behaviour name="hi" who="Bob"/>
      <seq repeat="user"><nop duration="5"/></seq>
      <excl ev_name="user" begin="5" duration="6" end="7" repeat="1" ev_val="x">
        <talk ev_val="0">Hi</talk>
        <behaviour name="hi" ev_val="1" who="Ann"/>
      </excl>
    </act>
  </story>
</fml>
"""


def test_every_element_and_attribute_lands_in_the_model():
    doc = fml.parse(FULL, source="full.fml")
    kinds = [type(c) for c in doc.model.children]
    assert kinds == [m.Character, m.Img, m.Range, m.Param, m.Sound, m.Event, m.Template]
    assert doc.model.children[0].name == "ali"
    assert (doc.model.children[1].src, doc.model.children[1].type) == ("ali.jpg", "front")
    assert (doc.model.children[2].type, doc.model.children[2].val) == ("left", "60")
    assert doc.model.params == {"fps": "30"}
    assert doc.model.children[4].src == "voices/ali"
    assert doc.model.events["user"].val == "-1"
    template = doc.model.templates["hi"]
    assert isinstance(template.children[0], m.Seq)
    par = doc.story.children[0].children[0]
    assert isinstance(par, m.Par)
    assert (par.begin, par.duration, par.end, par.repeat) == ("10", "2s", "3000", "2")
    talk, expr, hdmv, fap, nop = par.children
    assert talk.text == "Hello there"  # whitespace runs collapse
    assert (talk.begin, talk.duration, talk.end, talk.ev_val) == ("1", "2", "3", "4")
    assert (expr.type, expr.val, expr.end, expr.ev_val) == ("smile", "80", "1.5s", "a")
    assert (hdmv.type, hdmv.val) == ("pitch", "-5")
    assert (fap.type, fap.val, fap.ev_val) == ("48", "200", "c")
    assert (nop.begin, nop.duration, nop.end, nop.ev_val) == ("1", "2", "3", "d")
    behaviour, seq, excl = doc.story.children[1].children
    assert (behaviour.name, behaviour.params) == ("hi", {"who": "Bob"})
    assert seq.repeat == "user"
    assert (excl.ev_name, excl.begin, excl.duration, excl.end, excl.repeat, excl.ev_val) == \
        ("user", "5", "6", "7", "1", "x")
    assert excl.children[1].ev_val == "1" and excl.children[1].params == {"who": "Ann"}


def test_nodes_keep_the_line_and_column_of_their_start_tag():
    doc = fml.parse(FULL)
    par = doc.story.children[0].children[0]
    assert (par.line, par.col) == (14, 7)
    assert (par.children[1].line, par.children[1].col) == (16, 9)
    assert doc.model.children[0].line == 4


def test_bytes_and_str_with_encoding_declaration_parse_alike():
    assert fml.parse(FULL) == fml.parse(FULL.encode("utf-8"))


def test_figure_3_3_model_and_template(story):
    doc = story("fig3-3-templates.fml")
    assert [type(c) for c in doc.model.children] == [m.Img, m.Range, m.Template]
    assert doc.model.templates["hi"].children[0].begin == "0"
    behaviour = doc.story.children[0].children[0]
    assert isinstance(behaviour, m.Behaviour) and behaviour.name == "hi"


def test_figure_3_6_decision(story):
    doc = story("fig3-6-decision.fml")
    excl = doc.story.children[0].children[0]
    assert isinstance(excl, m.Excl) and excl.ev_name == "user"
    assert [(c.ev_val, c.text) for c in excl.children] == [("0", "Hello"), ("1", "Bye")]


def test_figure_3_8_two_events(story):
    doc = story("fig3-8-events.fml")
    assert set(doc.model.events) == {"quit", "select"}
    loop = doc.story.children[0].children[0]
    assert loop.repeat == "quit" and isinstance(loop.children[1], m.Excl)


def test_every_bundled_story_parses_and_resolves(story):
    from core.paths import ASSETS
    names = sorted(p.name for p in (ASSETS / "stories").glob("*.fml"))
    assert {"demo.fml", "fig3-3-templates.fml", "fig3-6-decision.fml", "fig3-7-static.fml",
            "fig3-8-events.fml"} <= set(names)
    for name in names:
        fml.resolve(story(name))


def test_demo_uses_talk_expr_hdmv_excl_and_repeat(story):
    doc = story("demo.fml")
    tags = {node.TAG for node in doc.walk()}
    assert {"talk", "expr", "hdmv", "excl", "behaviour", "template"} <= tags
    assert any(getattr(node, "repeat", None) for node in doc.walk())
    timeline = fml.resolve(doc)
    assert timeline.pending is None and timeline.duration_ms > 3000

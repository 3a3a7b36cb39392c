"""Comments and the author's layout through parse -> edit -> write: hypothesis documents get
comments before elements and at the ends of containers (and blank lines); written back with
no edit they are the same text to the character, after random edits (set, remove, move, add)
every comment whose node is still there is kept once and the structure is the edited model's,
and undoing the edits gives the author's text back exactly."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

import core.fml as fml
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.edits import AddNode, MoveNode, RemoveNode, SetAttribute
from core.fml.writer import to_element
from tests.core.fml.test_roundtrip import documents

KEEP = etree.XMLParser(remove_blank_text=False)
PLAIN = etree.XMLParser(remove_comments=True, remove_blank_text=True)


def decorate(text: str, data) -> tuple[str, dict[str, int], dict[str, int]]:
    """`text` with comments added: {comment: element index} for those before an element and
    for those at the end of a container. Layout is kept: each comment on its own line."""
    root = etree.fromstring(text, KEEP)
    elements = list(root.iter())
    before, at_end = {}, {}
    for k, el in enumerate(elements[1:], start=1):
        if data.draw(st.integers(0, 3), label=f"before {k}") == 0:
            name = f"c{k} <&> before"
            comment = etree.Comment(f" {name} ")
            prev = el.getprevious()
            space = (prev.tail if prev is not None else el.getparent().text) or "\n"
            blank = "\n" if data.draw(st.booleans(), label=f"blank {k}") else ""
            comment.tail = blank + space
            el.addprevious(comment)
            before[name] = k
    for k, el in enumerate(elements):
        kids = [c for c in el if isinstance(c.tag, str)]
        if kids and el.tag != "talk" and data.draw(st.integers(0, 3), label=f"end {k}") == 0:
            name = f"e{k} at the end"
            comment = etree.Comment(f" {name} ")
            last = el[-1]
            comment.tail = last.tail
            last.tail = last.tail + "  " if last.tail else "\n"
            last.addnext(comment)
            at_end[name] = k
    return etree.tostring(root, encoding="unicode") + "\n", before, at_end


def shape(el) -> tuple:
    text = " ".join((el.text or "").split()) if el.tag == "talk" else ""
    return (el.tag, tuple(sorted(el.attrib.items())), text,
            tuple(shape(c) for c in el if isinstance(c.tag, str)))


def story_nodes(doc: m.Document) -> list[m.Node]:
    return [n for n in doc.walk() if isinstance(n, m.STORY_ITEMS) and _in_story(doc, n)]


def _in_story(doc, node) -> bool:
    while not isinstance(node, m.Document):
        if node is doc.story:
            return True
        node = doc.parent_of(node)
    return False


def random_edit(doc: m.Document, data, k: int):
    nodes = story_nodes(doc)
    if not nodes:
        acts = doc.story.children
        return AddNode(doc, acts[0], m.Nop(duration="100")) if acts else None
    node = data.draw(st.sampled_from(nodes), label=f"node {k}")
    kind = data.draw(st.sampled_from(["set", "remove", "move", "add"]), label=f"edit {k}")
    try:
        if kind == "set":
            name = "duration" if not isinstance(node, m.Behaviour) else "ev_val"
            return SetAttribute(doc, node, name, "123")
        if kind == "remove":
            return RemoveNode(doc, node)
        holders = [n for n in doc.walk() if isinstance(n, (m.Seq, m.Par, m.Act)) and _in_story(doc, n)]
        target = data.draw(st.sampled_from(holders), label=f"target {k}")
        if kind == "move":
            return MoveNode(doc, node, target, 0)
        return AddNode(doc, target, m.Talk(text=f"new {k}"), 0)
    except ShowFaceError:
        return None


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents(), st.data())
def test_comments_and_layout_survive_edits(doc, data):
    text, before, at_end = decorate(fml.dumps(doc), data)
    parsed = fml.parse(text)
    assert parsed == doc                                  # comments are not part of the model
    assert fml.dumps(parsed) == text                      # no edit: the author's text itself
    nodes = list(parsed.walk())                           # element k is walk()[k - 1]
    done = []
    for k in range(data.draw(st.integers(1, 4), label="edits")):
        command = random_edit(parsed, data, k)
        if command is not None:
            command.do()
            done.append(command)
    out = fml.dumps(parsed)
    written = etree.fromstring(out.encode(), PLAIN)
    assert shape(written) == shape(to_element(parsed))   # the edited model, nothing else
    alive = {id(n) for n in parsed.walk()}
    for name, k in list(before.items()) + list(at_end.items()):
        node = nodes[k - 1] if k else None
        if node is None or id(node) in alive:
            assert out.count(f"<!-- {name} -->") == 1, (name, out)
    for command in reversed(done):
        command.undo()
    assert fml.dumps(parsed) == text                      # undone: the author's text again


def test_a_changed_element_keeps_its_comment_and_its_neighbours_layout():
    text = """<?xml version="1.0" encoding="UTF-8"?>
<!-- my story -->
<fml>
  <model><param name="fps" val="25"/></model>
  <story>
    <act>
      <par>
        <!-- the greeting -->
        <talk>Hello   there</talk>
        <expr   type="smile"  val="40"
                duration="800"/>   <!-- a wide smile -->
        <!-- last words -->
      </par>
    </act>
  </story>
</fml>
"""
    doc = fml.parse(text)
    par = doc.story.children[0].children[0]
    SetAttribute(doc, par.children[0], "duration", "900").do()
    out = fml.dumps(doc)
    assert out.startswith("<!-- my story -->\n<fml>")
    assert '<!-- the greeting -->\n        <talk duration="900">Hello   there</talk>' in out
    assert '<expr   type="smile"  val="40"\n                duration="800"/>   <!-- a wide smile -->' in out
    assert "<!-- last words -->\n      </par>" in out
    # wrapped one level deeper (what adding a block beside an act's content does)
    act = doc.story.children[0]
    from core.authoring.commands import SetChildren
    SetChildren(doc, act, [m.Par(children=[m.Seq(children=[par]), m.Nop(duration="5")])]).do()
    out = fml.dumps(doc)
    assert fml.parse(out) == doc
    for comment in ("the greeting", "a wide smile", "last words"):
        assert out.count(comment) == 1
    assert "\n            <!-- the greeting -->\n            <talk" in out    # re-indented with it


def test_save_keeps_comments(tmp_path):
    from core.paths import ASSETS
    source = ASSETS / "stories" / "demo.fml"
    doc = fml.load(source)
    fml.save(doc, tmp_path / "demo.fml")
    assert (tmp_path / "demo.fml").read_text() == source.read_text()


def test_bytes_with_a_byte_order_mark_and_a_declaration(tmp_path):
    data = ('\ufeff<?xml version="1.0" encoding="UTF-8"?>\n<!-- note é -->\n<fml><model/><story><act>'
            '<nop duration="5"/></act></story></fml>\n').encode("utf-8")
    doc = fml.parse(data)
    assert fml.dumps(doc) == '<!-- note é -->\n<fml><model/><story><act><nop duration="5"/></act></story></fml>\n'
    fml.save(doc, tmp_path / "s.fml")
    assert fml.load(tmp_path / "s.fml") == doc


def test_a_latin1_file_keeps_its_comments_and_saves_as_utf8(tmp_path):
    data = ('<?xml version="1.0" encoding="ISO-8859-1"?>\n<fml><model/><story><act><talk>café</talk>'
            '<!-- x --></act></story></fml>').encode("latin-1")
    doc = fml.parse(data)
    assert doc.story.children[0].children[0].text == "café"
    assert fml.dumps(doc) == '<fml><model/><story><act><talk>café</talk><!-- x --></act></story></fml>\n'
    fml.save(doc, tmp_path / "s.fml")
    assert fml.load(tmp_path / "s.fml") == doc


def test_a_text_not_read_exactly_is_written_plainly():
    data = '<fml><model/><story><act><talk>ok</talk><!-- x --></act></story></fml>'.encode("utf-16")
    doc = fml.parse(data)                               # lxml reads UTF-16; the copy would not
    assert fml.parse(fml.dumps(doc)) == doc
    assert "<!--" not in fml.dumps(doc)


def test_adopt_source_takes_the_new_texts_comments_and_keeps_the_nodes():
    from core.fml.writer import adopt_source
    doc = fml.parse("<fml><model/><story><act><nop duration='5'/></act></story></fml>")
    nop = doc.story.children[0].children[0]
    text = "<fml>\n  <model/>\n  <story>\n    <act>\n      <!-- wait -->\n      <nop duration='5'/>\n    </act>\n  </story>\n</fml>\n"
    adopt_source(doc, fml.parse(text))
    assert doc.story.children[0].children[0] is nop and fml.dumps(doc) == text
    SetAttribute(doc, nop, "duration", "7").do()
    assert "<!-- wait -->\n      <nop duration='7'/>" in fml.dumps(doc)   # the author's quotes

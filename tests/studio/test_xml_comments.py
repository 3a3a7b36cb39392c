"""The XML view keeps the user's comments and layout when the timeline edits the story: type a
commented story, apply it, drag and edit on the timeline, undo; the text keeps every comment
and every line the edit did not touch."""
from __future__ import annotations

import pytest
from PySide6.QtCore import Qt

from core.fml import parse
from tests.studio.gui_driving import click, drag, story_panels

TEXT = """<!-- a story with notes -->
<fml>
  <model>
    <param name="fps" val="25"/>   <!-- PAL -->
  </model>
  <story>
    <act>
      <par>
        <!-- first the words -->
        <talk>Good morning to you.</talk>

        <!-- then a smile, late -->
        <expr type="smile"   val="60" begin="400" duration="900"/>
      </par>
      <!-- more to come -->
    </act>
  </story>
</fml>
"""


@pytest.fixture
def panels(window):
    return story_panels(window, window.story.xml_dock)


def test_timeline_edits_keep_the_users_comments(qtbot, panels, window):
    xml, tl, session = panels.xml, panels.timeline, panels.session
    xml.editor.setPlainText(TEXT)
    assert xml.apply()
    assert xml.editor.toPlainText() == TEXT
    tl.scene.flush()
    smile = next(b for b in session.layout().blocks if b.kind == "expr")
    p = tl.block_point(smile.id)
    drag(tl.view, (p.x(), p.y()), (p.x() + 400 * tl.scene.geometry.px_per_ms, p.y()))
    tl.scene.flush()
    text = xml.editor.toPlainText()
    assert 'begin="800"' in text and parse(text) == session.doc
    changed = [(a, b) for a, b in zip(TEXT.splitlines(), text.splitlines()) if a != b]
    assert len(text.splitlines()) == len(TEXT.splitlines())
    assert len(changed) == 1 and "smile" in changed[0][1]          # only the dragged block's line
    # a new block from the palette: the comments are still there, the new line is plain
    qtbot.mouseClick(tl.buttons["hdmv"], Qt.MouseButton.LeftButton)
    row = next(r for r in tl.scene.geometry.rows if r.key == "head")
    click(tl.view, tl.scene.geometry.x(200), row.top + row.height / 2)
    tl.scene.flush()
    text = xml.editor.toPlainText()
    for note in ("a story with notes", "PAL", "first the words", "then a smile, late", "more to come"):
        assert text.count(note) == 1, note
    assert '        <hdmv type="yaw" val="20" duration="1000" begin="200"/>' in text or \
        '<hdmv type="yaw" val="20" begin="200" duration="1000"/>' in text
    window.grab().save("/tmp/xml_comments.png")
    # undo both: the user's own text, to the character
    window.undo_stack.undo()
    window.undo_stack.undo()
    assert xml.editor.toPlainText() == TEXT


def test_a_comment_typed_in_the_xml_survives_the_next_timeline_edit(qtbot, panels, window):
    xml, tl, session = panels.xml, panels.timeline, panels.session
    xml.editor.setPlainText(TEXT)
    assert xml.apply()
    steps = window.undo_stack.index()
    noted = TEXT.replace("<!-- more to come -->", "<!-- more to come -->\n      <!-- typed later -->")
    xml.editor.setPlainText(noted)
    assert xml.apply()
    assert window.undo_stack.index() == steps          # nothing to undo: the model is the same
    tl.scene.flush()
    talk = next(b for b in session.layout().blocks if b.kind == "talk")
    session.select(talk)
    assert panels.properties.set_value("text", "Good evening to you.")
    text = xml.editor.toPlainText()
    assert "<!-- typed later -->" in text and "Good evening to you." in text
    assert text == noted.replace("Good morning", "Good evening")

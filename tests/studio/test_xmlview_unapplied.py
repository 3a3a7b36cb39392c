"""A text in the XML view that does not parse is the user's unfinished work: an edit made
elsewhere meanwhile (the Templates dock, the timeline, undo) leaves it there, still marked,
and says so; Revert shows the story; opening another story shows that one."""
from __future__ import annotations

from core.fml import dumps, parse
from core.paths import ASSETS

STORY = (ASSETS / "stories" / "fig3-3-templates.fml").read_text(encoding="utf-8")


def test_an_outside_edit_keeps_the_users_unparsed_text(qtbot, window):
    panels = window.story
    session, xml = panels.session, panels.xml
    session.set_document(parse(STORY))
    good = xml.editor.toPlainText()
    bad = good.replace('<range type="left" val="60"/>', '<range type="left" val="60"')
    xml.editor.setPlainText(bad)
    assert not xml.apply()
    line = xml.error_lines()
    assert line
    assert panels.templates.rename_to(session.doc.model.templates["hi"], "hello")
    assert xml.editor.toPlainText() == bad                  # nothing the user typed is lost
    assert xml.error_lines() == line
    assert "changed elsewhere" in xml.status.text()
    assert session.doc.story.children[0].children[0].name == "hello"
    xml.revert_button.click()
    assert xml.editor.toPlainText() == dumps(session.doc) and not xml.error_lines()
    assert 'name="hello"' in xml.editor.toPlainText()


def test_opening_another_story_replaces_an_unparsed_text(qtbot, window):
    panels = window.story
    session, xml = panels.session, panels.xml
    xml.editor.setPlainText("<fml><model>")
    assert not xml.apply()
    session.set_document(parse(STORY))
    assert xml.editor.toPlainText() == dumps(session.doc) and not xml.error_lines()

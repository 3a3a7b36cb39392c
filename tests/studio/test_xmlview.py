"""The FML source view in step with the timeline both ways; errors marked at their line while
the last good timeline stays; every change undoable."""
from __future__ import annotations

import pytest

from core.fml import dumps, parse


@pytest.fixture
def panels(window):
    return window.story


def labels(panels):
    panels.timeline.scene.flush()
    return sorted(i.block.label for i in panels.timeline.scene.block_items.values())


def test_edit_xml_and_the_timeline_follows(qtbot, panels, window):
    xml, session = panels.xml, panels.session
    before = labels(panels)
    text = xml.editor.toPlainText().replace("Have a nice day.", "See you tomorrow.")
    text = text.replace('<expr type="surprise" val="30"', '<expr type="fear" val="45"')
    xml.editor.setPlainText(text)
    qtbot.waitUntil(lambda: "See you tomorrow." in labels(panels), timeout=5000)  # after the pause
    now = labels(panels)
    assert "Have a nice day." in before and "Have a nice day." not in now
    assert "fear 45" in now and "surprise 30" not in now
    assert parse(text) == session.doc
    window.undo_stack.undo()
    assert labels(panels) == before
    assert "Have a nice day." in xml.editor.toPlainText()      # the text follows the undo


def test_errors_marked_at_their_line_last_good_timeline_kept(qtbot, panels):
    xml, session = panels.xml, panels.session
    good = dumps(session.doc)
    before = labels(panels)
    lines = xml.editor.toPlainText().splitlines()
    k = next(i for i, ln in enumerate(lines) if "surprise" in ln)
    lines[k] = lines[k].replace('val="30"', 'val="300"')          # outside 0..100
    xml.editor.setPlainText("\n".join(lines))
    assert not xml.apply()
    assert xml.error_lines() == [k + 1]
    assert "0..100" in xml.status.text()
    assert [s.cursor.blockNumber() for s in xml.editor.extraSelections()] == [k]
    assert xml.editor.bad_lines == {k + 1}                      # the gutter marks it too
    assert dumps(session.doc) == good and labels(panels) == before
    lines[k] = lines[k].replace("<expr", "<expr").replace("/>", ">")   # not well-formed
    xml.editor.setPlainText("\n".join(lines))
    assert not xml.apply()
    assert xml.error_lines() and dumps(session.doc) == good
    # fixing it applies, and the marks go
    xml.editor.setPlainText(good.replace('val="30"', 'val="35"'))
    assert xml.apply()
    assert xml.error_lines() == [] and "surprise 35" in labels(panels)


def test_timeline_edit_rewrites_the_text(qtbot, panels):
    xml, session = panels.xml, panels.session
    panels.timeline.scene.flush()
    expr = next(b for b in session.layout().blocks if "surprise" in b.label)
    session.select(expr)
    assert panels.properties.set_value("val", "55")
    assert 'type="surprise" val="55"' in xml.editor.toPlainText()
    assert not panels.properties.set_value("val", "155")           # refused, field marked
    assert "0..100" in panels.properties.error.text()
    assert 'val="155"' not in xml.editor.toPlainText()


def test_selecting_a_block_shows_its_tag(qtbot, panels):
    xml, session = panels.xml, panels.session
    panels.timeline.scene.flush()
    for label in ("surprise 30", "yaw 15", "That makes me sad."):
        block = next(b for b in session.layout().blocks if b.label == label)
        session.select(block)
        line = xml.editor.toPlainText().splitlines()[xml.selected_line - 1]
        assert line.strip().startswith(f"<{block.kind}") and label.split()[0] in line
        assert xml.editor.textCursor().blockNumber() == xml.selected_line - 1

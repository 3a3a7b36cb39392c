"""Reordering on the timeline with the mouse: a block dragged past its neighbour in a seq
changes places with it; one dropped on a seq's bar joins that seq; one undo step each, and the
XML view follows."""
from __future__ import annotations

import pytest
from PySide6.QtCore import QEvent

from core.fml import parse
from tests.core.authoring.test_reorder import STORY
from tests.studio.gui_driving import drag, send_mouse, story_panels


@pytest.fixture
def panels(window):
    panels = story_panels(window)
    panels.session.set_document(parse(STORY))
    panels.timeline.scene.flush()
    return panels


def _seq_children(doc):
    return [c.TAG for c in doc.story.children[0].children[0].children[0].children]


def test_drag_a_block_before_its_neighbour(qtbot, panels, window):
    tl, session = panels.timeline, panels.session
    g = tl.scene.geometry
    smile = next(b for b in session.layout().blocks if "smile 50" in b.label)
    p = tl.block_point(smile.id)
    count = window.undo_stack.count()
    # half-way through the drag the place it would take is marked: before the pause, at 0 s
    send_mouse(tl.view, QEvent.Type.MouseButtonPress, p.x(), p.y())
    send_mouse(tl.view, QEvent.Type.MouseMove, p.x() - 1000 * g.px_per_ms, p.y())
    assert tl.scene.reorder_mark.isVisible()
    assert tl.scene.reorder_mark.line().x1() == pytest.approx(g.x(0.0))
    assert "before 'pause'" in window.statusBar().currentMessage()
    send_mouse(tl.view, QEvent.Type.MouseButtonRelease, p.x() - 1000 * g.px_per_ms, p.y())
    tl.scene.flush()
    assert not tl.scene.reorder_mark.isVisible()
    tl.scene.flush()
    assert _seq_children(session.doc) == ["expr", "nop", "hdmv"]
    assert window.undo_stack.count() == count + 1
    assert window.undo_stack.undoText().startswith("move <expr> before")
    xml = panels.xml.editor.toPlainText()
    assert xml.index('type="smile"') < xml.index("<nop")
    assert parse(xml) == session.doc
    window.undo_stack.undo()
    tl.scene.flush()
    assert _seq_children(session.doc) == ["nop", "expr", "hdmv"]
    assert panels.xml.editor.toPlainText().index("<nop") < panels.xml.editor.toPlainText().index('type="smile"')


def test_drop_a_block_on_a_seq_bar(qtbot, panels, window):
    tl, session = panels.timeline, panels.session
    g = tl.scene.geometry
    surprise = next(b for b in session.layout().blocks if "surprise" in b.label)
    bar = next(i for i in tl.scene.group_items if i.group.path.endswith("par/seq[1]"))
    p = tl.block_point(surprise.id)
    target_x = g.x(900) + (p.x() - g.x(surprise.start_ms))     # its start at 900 ms
    drag(tl.view, (p.x(), p.y()), (target_x, bar.rect().center().y()), steps=6)
    tl.scene.flush()
    kids = session.doc.story.children[0].children[0].children[0].children
    assert [getattr(k, "type", k.TAG) for k in kids] == ["nop", "surprise", "smile", "yaw"]
    assert window.undo_stack.undoText() == "move <expr> into <seq>"
    window.grab().save("/tmp/reorder.png")
    window.undo_stack.undo()
    assert len(session.doc.story.children[0].children[0].children) == 3

"""The timeline FML editor driven like a user: palette, clicks and drags on the view, keys; the
XML it makes parses to the same model; undo through the main window's stack."""
from __future__ import annotations

import pytest
from PySide6.QtCore import Qt

from core.authoring.layout import MAIN
from core.fml import dumps, parse, resolve
from core.fml import model as m
from tests.studio.gui_driving import click, drag, row_y, story_panels


@pytest.fixture
def panels(window):
    return story_panels(window)


def place(qtbot, panels, kind, t_ms, row):
    tl = panels.timeline
    qtbot.mouseClick(tl.buttons[kind], Qt.MouseButton.LeftButton)
    assert tl.scene.tool == ("move", kind)
    tl.scene.flush()
    click(tl.view, tl.scene.geometry.x(t_ms), row_y(tl.scene, row))
    tl.scene.flush()
    assert tl.scene.tool is None


def test_build_a_story_by_actions_only(qtbot, panels, window):
    panels.new_story()
    tl, doc = panels.timeline, panels.session.doc
    place(qtbot, panels, "talk", 0, "speech")
    place(qtbot, panels, "expr", 1200, "expression")
    place(qtbot, panels, "hdmv", 2000, "head")
    lay = panels.session.layout()
    assert sorted(b.kind for b in lay.blocks) == ["expr", "hdmv", "talk"]
    expr = next(b for b in lay.blocks if b.kind == "expr")
    assert int(expr.node.begin) % 40 == 0        # snapped to the 25 fps frame grid
    # drag the expression 300 ms later, stretch the talk by its end edge
    g = tl.scene.geometry
    p = tl.block_point(expr.id)
    drag(tl.view, (p.x(), p.y()), (p.x() + 300 * g.px_per_ms, p.y()))
    tl.scene.flush()
    moved = next(b for b in panels.session.layout().blocks if b.kind == "expr")
    assert moved.start_ms == pytest.approx(expr.start_ms + 300, abs=41)
    talk = next(b for b in panels.session.layout().blocks if b.kind == "talk")
    p = tl.block_point(talk.id, "end")
    drag(tl.view, (p.x(), p.y()), (p.x() + 600 * g.px_per_ms, p.y()))
    tl.scene.flush()
    stretched = next(b for b in panels.session.layout().blocks if b.kind == "talk")
    assert stretched.node.duration is not None
    assert stretched.end_ms - stretched.start_ms == pytest.approx(float(stretched.node.duration))
    assert stretched.end_ms == pytest.approx(talk.end_ms + 600, abs=60)
    # the XML view shows the same story, and it parses to the same model
    text = panels.xml.editor.toPlainText()
    again = parse(text)
    assert again == doc
    assert resolve(again).to_json() == resolve(doc).to_json()
    # every action was one undo step
    assert window.undo_stack.count() == 5
    while window.undo_stack.canUndo():
        window.undo_stack.undo()
    assert doc.story.children == []
    assert parse(panels.xml.editor.toPlainText()) == doc


def test_select_split_delete_and_keys(qtbot, panels):
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    talk = next(b for b in session.layout().blocks if "ShowFace" in b.label)
    p = tl.block_point(talk.id)
    click(tl.view, p.x(), p.y())
    assert session.selection.id == talk.id
    assert panels.properties.value("text") == talk.label
    session.set_time((talk.start_ms + talk.end_ms) / 2)
    tl.actions_["split"].trigger()
    tl.scene.flush()
    talks = [b.label for b in session.layout().blocks if b.kind == "talk" and b.lane == MAIN]
    assert talk.label not in talks and any(t and t in talk.label for t in talks)
    expr = next(b for b in session.layout().blocks if "surprise" in b.label)
    p = tl.block_point(expr.id)
    click(tl.view, p.x(), p.y())
    tl.actions_["delete"].trigger()
    tl.scene.flush()
    assert not [b for b in session.layout().blocks if "surprise" in b.label]
    assert "surprise" not in panels.xml.editor.toPlainText()
    # a block from a template cannot be deleted on its own: a message, nothing changes
    before = dumps(session.doc)
    hello = next(b for b in session.layout().blocks if b.label.startswith("Hello"))
    session.select(hello)
    tl.actions_["delete"].trigger()
    assert dumps(session.doc) == before


def test_lanes_repeats_and_groups_on_the_scene(qtbot, panels):
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    lane_rows = [r for r in tl.scene.geometry.rows if r.lane != MAIN]
    assert [r.title for r in lane_rows] == ["mood = 0", "mood = 1"]
    for row in lane_rows:
        items = [i for i in tl.scene.block_items.values() if i.block.lane == row.lane]
        assert items and all(row.top <= i.rect().top() < row.top + row.height for i in items)
    # the repeated seq: its repeat is edited in the properties panel and the rounds follow
    group = next(gi for gi in tl.scene.group_items if "×2" in gi.group.label)
    r = group.rect()
    click(tl.view, r.center().x(), r.center().y())
    assert session.selection.path == group.group.path
    assert panels.properties.set_value("repeat", "3")
    tl.scene.flush()
    pitches = [b for b in session.layout().blocks if "pitch" in b.label]
    assert [b.iteration for b in pitches] == [0, 1, 2]
    assert not panels.properties.set_value("repeat", "-x-")      # not declared: refused
    assert panels.properties.error.text()
    # a group dragged later moves its whole content
    seq = next(g for g in session.layout().groups if g.path.endswith("/par/seq"))
    item = next(gi for gi in tl.scene.group_items if gi.group.path == seq.path)
    c = item.rect().center()
    drag(tl.view, (c.x(), c.y()), (c.x() + 200 * tl.scene.geometry.px_per_ms, c.y()))
    tl.scene.flush()
    after = next(g for g in session.layout().groups if g.path == seq.path)
    assert after.start_ms == pytest.approx(seq.start_ms + 200, abs=41)
    assert isinstance(after.node, m.Seq) and after.node.begin is not None


def test_speech_drawn_under_talk_blocks(qtbot, panels):
    from PySide6.QtWidgets import QGraphicsPathItem, QGraphicsRectItem
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    talk = next(i for i in tl.scene.block_items.values() if "ShowFace" in i.block.label)
    waves = [c for c in talk.childItems() if isinstance(c, QGraphicsPathItem)]
    assert waves and waves[0].path().elementCount() > 100
    visemes = [c for c in talk.childItems() if isinstance(c, QGraphicsRectItem)]
    assert len(visemes) > 5
    assert all(c.rect().top() >= talk.rect().bottom() for c in visemes)   # under the block
    spans = [c.rect() for c in visemes]
    assert spans[0].left() >= talk.rect().left() - 1 and spans[-1].right() <= talk.rect().right() + 1


def test_zoom_and_ruler_scrub(qtbot, panels):
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    before = tl.scene.geometry.px_per_ms
    tl.actions_["zoom_in"].trigger()
    assert tl.scene.geometry.px_per_ms == pytest.approx(before * 1.25)
    click(tl.view, tl.scene.geometry.x(1000), 20)
    assert session.time_ms == pytest.approx(1000, abs=40)
    x = tl.scene.playhead.line().x1()
    assert x == pytest.approx(tl.scene.geometry.x(session.time_ms))


def test_drop_from_palette_and_place_a_behaviour(qtbot, panels):
    from PySide6.QtCore import QMimeData, QPointF
    from PySide6.QtGui import QDropEvent
    from studio.timeline.panel import MIME
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    lane = next(r for r in tl.scene.geometry.rows if r.title == "mood = 0")
    start = min(b.start_ms for b in session.layout().blocks if b.lane == lane.lane)
    mime = QMimeData()
    mime.setData(MIME, b"move:fap")
    at = tl.view.mapFromScene(QPointF(tl.scene.geometry.x(start + 400), lane.top + lane.height / 2))
    drop = QDropEvent(QPointF(at), Qt.DropAction.CopyAction, mime, Qt.MouseButton.LeftButton,
                      Qt.KeyboardModifier.NoModifier)
    tl.view.dropEvent(drop)
    tl.scene.flush()
    faps = [b for b in session.layout().blocks if b.kind == "fap"]
    assert len(faps) == 1 and faps[0].lane == lane.lane
    assert faps[0].start_ms == pytest.approx(start + 400, abs=41)
    # a behaviour from the template menu, placed by a click in Act 2
    tl._fill_behaviours()
    action = next(a for a in tl.behaviour_menu.actions() if a.text() == "greet")
    action.trigger()
    assert tl.scene.tool == ("behaviour", "greet")
    click(tl.view, tl.scene.geometry.x(2500), row_y(tl.scene, "speech"))
    tl.scene.flush()
    hellos = [b for b in session.layout().blocks if b.label == "Hello, everyone!"]
    assert len(hellos) == 2 and not hellos[1].editable
    assert hellos[1].start_ms == pytest.approx(2500, abs=41)
    assert parse(panels.xml.editor.toPlainText()) == session.doc


def test_save_story_into_the_project_and_reopen(qtbot, panels, window):
    panels.timeline.scene.flush()
    target = window.project.folder / "stories" / "hello.fml"
    assert panels.save_as(target)
    assert window.project.stories == ["stories/hello.fml"]
    window.undo_stack.undo()                      # listing the story is an undoable step
    assert window.project.stories == []
    window.undo_stack.redo()
    panels.new_story()
    assert panels.session.doc.story.children == []
    panels.project_changed(window.project)        # what opening the project does
    assert panels.session.path == target and len(panels.session.doc.story.children) == 3


def test_drag_a_block_into_a_branch_lane(qtbot, panels):
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    expr = next(b for b in session.layout().blocks if "surprise" in b.label)
    lane = next(r for r in tl.scene.geometry.rows if r.title == "mood = 1")
    start = min(b.start_ms for b in session.layout().blocks if b.lane == lane.lane)
    p = tl.block_point(expr.id)
    target_x = tl.scene.geometry.x(start + 300) + (p.x() - tl.scene.geometry.x(expr.start_ms))
    drag(tl.view, (p.x(), p.y()), (target_x, lane.top + lane.height - 8))
    tl.scene.flush()
    moved = next(b for b in session.layout().blocks if "surprise" in b.label)
    assert moved.lane == lane.lane
    assert moved.start_ms == pytest.approx(start + 300, abs=60)
    assert parse(panels.xml.editor.toPlainText()) == session.doc


def test_acts_group_length_and_fit(qtbot, panels):
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    acts = session.layout().sections
    click(tl.view, tl.scene.geometry.x((acts[1].start_ms + acts[1].end_ms) / 2), 6)
    assert session.selection.act == 1
    assert "Act 2" in panels.properties.title.text()
    tl.actions_["delete"].trigger()
    tl.scene.flush()
    assert len(session.layout().sections) == 2
    assert not [b for b in session.layout().blocks if "ShowFace" in b.label]
    panels.window.undo_stack.undo()
    tl.scene.flush()
    rep = next(gi for gi in tl.scene.group_items if "×2" in gi.group.label)
    r = rep.rect()
    g = tl.scene.geometry
    drag(tl.view, (r.right() - 2, r.center().y()), (r.right() - 2 + 600 * g.px_per_ms, r.center().y()))
    tl.scene.flush()
    after = next(gr for gr in session.layout().groups if gr.path == rep.group.path)
    assert after.end_ms - after.start_ms == pytest.approx(rep.group.end_ms - rep.group.start_ms + 600, abs=60)
    assert after.node.duration is not None
    tl.actions_["fit"].trigger()
    end_x = g.x(session.layout().duration_ms)
    assert tl.view.viewport().width() - 80 < end_x <= tl.view.viewport().width()


def test_duplicate_a_block(qtbot, panels):
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    expr = next(b for b in session.layout().blocks if "surprise" in b.label)
    session.select(expr)
    tl.actions_["duplicate"].trigger()
    tl.scene.flush()
    both = sorted((b for b in session.layout().blocks if "surprise" in b.label), key=lambda b: b.start_ms)
    assert len(both) == 2
    assert both[1].start_ms == pytest.approx(expr.end_ms, abs=41)
    assert both[1].end_ms - both[1].start_ms == pytest.approx(expr.end_ms - expr.start_ms)


def test_double_click_edits_and_escape_disarms(qtbot, panels):
    from PySide6.QtCore import QEvent
    from tests.studio.gui_driving import send_mouse
    tl, session = panels.timeline, panels.session
    tl.scene.flush()
    expr = next(b for b in session.layout().blocks if "surprise" in b.label)
    p = tl.block_point(expr.id)
    send_mouse(tl.view, QEvent.Type.MouseButtonDblClick, p.x(), p.y())
    assert session.selection.id == expr.id
    qtbot.waitUntil(lambda: panels.properties.fields["val"].hasFocus(), timeout=3000)
    qtbot.mouseClick(tl.buttons["talk"], Qt.MouseButton.LeftButton)
    assert tl.scene.tool is not None
    tl.actions_["cancel"].trigger()
    assert tl.scene.tool is None and not tl.buttons["talk"].isChecked()

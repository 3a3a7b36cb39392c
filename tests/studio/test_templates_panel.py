"""Templates made, filled, renamed, parameterised, placed and deleted from the Templates dock
and the Properties panel, never typing XML: each step is one undo step and the XML view shows
the same model."""
from __future__ import annotations

import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QDropEvent

from core.fml import dumps, parse
from core.fml import model as m
from studio.timeline.templates_panel import TemplatePart
from tests.studio.gui_driving import click, row_y, story_panels


@pytest.fixture
def panels(window):
    panels = story_panels(window, window.story.templates_dock)
    panels.timeline.scene.flush()
    return panels


def _in_step(panels):
    assert parse(panels.xml.editor.toPlainText()) == panels.session.doc


def test_make_fill_rename_and_place_a_template(qtbot, panels, window):
    tp, props, session, tl = panels.templates, panels.properties, panels.session, panels.timeline
    original = dumps(session.doc)
    start = window.undo_stack.index()
    assert tp.tree.topLevelItem(0).text(0) == "greet(smile, who)  · used 1×"
    qtbot.mouseClick(tp.buttons["new"], Qt.MouseButton.LeftButton)
    template = session.doc.model.templates["template"]
    par = template.children[0]
    tp.tree.setCurrentItem(tp.item_of(par))
    next(a for a in tp.add_menu.actions() if a.text() == "Talk").trigger()
    talk = par.children[0]
    assert isinstance(talk, m.Talk) and isinstance(session.selection, TemplatePart)
    assert props.node is talk                               # the part is in Properties
    assert props.set_value("text", "Welcome, {guest}!")
    assert talk.text == "Welcome, {guest}!"
    assert "{guest}" in panels.xml.editor.toPlainText()
    next(a for a in tp.add_menu.actions() if a.text() == "Expression").trigger()
    expr = par.children[1]
    assert isinstance(expr, m.Expr) and tp.selected_node() is expr
    assert props.set_value("val", "{joy}")
    assert not props.set_value("duration", "soon")          # not a time: refused, field red
    assert props.error.text()
    # rename in the Properties panel (the template row selected)
    tp.tree.setCurrentItem(tp.item_of(template))
    assert props.set_value("name", "welcome")
    assert set(session.doc.model.templates) == {"greet", "welcome"}
    _in_step(panels)
    # place it in the story: Place arms the timeline, a click puts the behaviour there
    qtbot.mouseClick(tp.buttons["place"], Qt.MouseButton.LeftButton)
    assert tl.scene.tool == ("behaviour", "welcome")
    click(tl.view, tl.scene.geometry.x(2500), row_y(tl.scene, "speech"))
    tl.scene.flush()
    use = next(n for n in session.doc.walk() if isinstance(n, m.Behaviour) and n.name == "welcome")
    assert use.params == {"guest": "50", "joy": "50"}
    group = next(g for g in session.layout().groups if g.node is use)
    session.select(group)
    assert props.set_value("guest", "Ada")
    tl.scene.flush()
    hello = next(b for b in session.layout().blocks if b.label == "Welcome, Ada!")
    assert not hello.editable and hello.start_ms == pytest.approx(2500, abs=41)
    qtbot.waitUntil(lambda: tp.tree.topLevelItem(1).text(0) == "welcome(guest, joy)  · used 1×",
                    timeout=2000)                            # the tree follows the document
    _in_step(panels)
    window.grab().save("/tmp/templates.png")
    # delete refused while it is used; every step undoes
    tp.tree.setCurrentItem(tp.item_of(session.doc.model.templates["welcome"]))
    assert not tp.delete()
    assert "recalled by 1 behaviour" in window.statusBar().currentMessage()
    assert window.undo_stack.index() - start == 8
    while window.undo_stack.index() > start:
        window.undo_stack.undo()
    assert dumps(session.doc) == original
    _in_step(panels)


def test_template_from_a_timeline_block_and_drag_one_in(qtbot, panels, window):
    from PySide6.QtCore import QMimeData
    tp, session, tl = panels.templates, panels.session, panels.timeline
    talk = next(b for b in session.layout().blocks if "ShowFace" in b.label)
    p = tl.block_point(talk.id)
    click(tl.view, p.x(), p.y())
    before = [(b.label, b.start_ms) for b in session.layout().blocks]
    qtbot.mouseClick(tp.buttons["from"], Qt.MouseButton.LeftButton)
    assert "template" in session.doc.model.templates
    tl.scene.flush()
    after = [(b.label, b.start_ms) for b in session.layout().blocks]
    assert after == before                                   # the story plays the same
    made = next(b for b in session.layout().blocks if "ShowFace" in b.label)
    assert not made.editable                                 # it comes from the template now
    assert window.undo_stack.undoText() == "make template 'template'"
    # a part moved down, then the template dragged onto the timeline as a new behaviour
    tp.tree.setCurrentItem(tp.item_of(session.doc.model.templates["greet"].children[0].children[0]))
    qtbot.mouseClick(tp.buttons["down"], Qt.MouseButton.LeftButton)
    assert [c.TAG for c in session.doc.model.templates["greet"].children[0].children] == ["expr", "talk"]
    item = tp.item_of(session.doc.model.templates["template"])
    mime = tp.tree.mimeData([item])
    row = next(r for r in tl.scene.geometry.rows if r.key == "speech")
    at = tl.view.mapFromScene(QPointF(tl.scene.geometry.x(9000), row.top + 10))
    tl.view.dropEvent(QDropEvent(QPointF(at), Qt.DropAction.CopyAction, mime,
                                 Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier))
    tl.scene.flush()
    uses = [n for n in session.doc.walk() if isinstance(n, m.Behaviour) and n.name == "template"]
    assert len(uses) == 2
    _in_step(panels)
    assert isinstance(mime, QMimeData)


def test_rename_in_the_tree_and_parameter(qtbot, panels):
    tp, session = panels.templates, panels.session
    item = tp.item_of(session.doc.model.templates["greet"])
    item.setText(0, "hello")                                 # what typing in the row does
    qtbot.waitUntil(lambda: "hello" in session.doc.model.templates, timeout=2000)
    assert all(b.name == "hello" for b in session.doc.walk() if isinstance(b, m.Behaviour))
    expr = session.doc.model.templates["hello"].children[0].children[1]
    tp.tree.setCurrentItem(tp.item_of(expr))
    assert tp.make_parameter("duration", "length")
    assert expr.duration == "{length}"
    use = next(b for b in session.doc.walk() if isinstance(b, m.Behaviour))
    assert use.params["length"] == "1200"
    _in_step(panels)


def test_keys_in_the_tree(qtbot, panels):
    tp, session = panels.templates, panels.session
    par = session.doc.model.templates["greet"].children[0]
    talk, expr = par.children
    tp.tree.setFocus()
    tp.tree.setCurrentItem(tp.item_of(expr))
    qtbot.keyClick(tp.tree, Qt.Key.Key_Up, Qt.KeyboardModifier.AltModifier)
    assert par.children == [expr, talk]
    tp.tree.setCurrentItem(tp.item_of(talk))
    qtbot.keyClick(tp.tree, Qt.Key.Key_Delete)
    assert par.children == [expr]
    _in_step(panels)


def test_editing_a_part_keeps_the_behaviours_valid(qtbot, panels, window):
    tp, props, session = panels.templates, panels.properties, panels.session
    talk = session.doc.model.templates["greet"].children[0].children[0]
    tp.tree.setCurrentItem(tp.item_of(talk))
    assert props.set_value("text", "Hi there, {guest}!")
    use = next(n for n in session.doc.walk() if isinstance(n, m.Behaviour))
    assert use.params == {"smile": "70", "guest": "guest"}     # who went, guest came
    _in_step(panels)                                            # the XML passes every check
    window.undo_stack.undo()
    assert use.params == {"who": "everyone", "smile": "70"} and talk.text == "Hello, {who}!"


def test_an_edit_whose_xml_would_not_read_back_is_refused(qtbot, panels):
    tp, props, session = panels.templates, panels.properties, panels.session
    assert tp.new_template("quiet")
    use = next(n for n in session.doc.walk() if isinstance(n, m.Behaviour))
    session.select(next(g for g in session.layout().groups if g.node is use))
    before = dumps(session.doc)
    # "quiet" has no {who}: the resolver would play it, the parser's checks would refuse it
    assert not props.set_value("name", "quiet")
    assert "no parameter" in props.error.text()
    assert dumps(session.doc) == before and use.name == "greet"


def test_double_click_a_block_from_a_behaviour_edits_its_template(qtbot, panels, window):
    from tests.studio.gui_driving import send_mouse
    from PySide6.QtCore import QEvent
    tl, session, props = panels.timeline, panels.session, panels.properties
    hello = next(b for b in session.layout().blocks if b.label == "Hello, everyone!")
    p = tl.block_point(hello.id)
    send_mouse(tl.view, QEvent.Type.MouseButtonPress, p.x(), p.y())
    send_mouse(tl.view, QEvent.Type.MouseButtonRelease, p.x(), p.y())
    send_mouse(tl.view, QEvent.Type.MouseButtonDblClick, p.x(), p.y())
    talk = session.doc.model.templates["greet"].children[0].children[0]
    assert isinstance(session.selection, TemplatePart) and session.selection.node is talk
    assert props.node is talk and "in template" in props.title.text()
    assert props.set_value("text", "Good day, {who}!")
    tl.scene.flush()
    assert any(b.label == "Good day, everyone!" for b in session.layout().blocks)
    _in_step(panels)


def test_a_behaviours_parameter_called_end_takes_any_text(qtbot, panels, window):
    """`end` of a behaviour is a parameter, not a time: Properties sets it to a sentence."""
    session, props = panels.session, panels.properties
    session.set_document(parse('<fml><model><template name="bye"><par><talk>{end}</talk></par>'
                               '</template></model><story><act><behaviour name="bye" end="Bye"/>'
                               '</act></story></fml>'))
    group = next(g for g in session.layout().groups if isinstance(g.node, m.Behaviour))
    session.select(group)
    assert props.set_value("end", "See you soon")
    assert group.node.params == {"end": "See you soon"}
    _in_step(panels)
    window.undo_stack.undo()
    assert group.node.params == {"end": "Bye"}

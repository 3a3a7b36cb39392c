"""Edits while loaded or playing (thesis 3.7.3): reversible commands over the model."""
from __future__ import annotations

import copy

import pytest

import core.fml as fml
from core.commands import CommandStack
from core.errors import ShowFaceError
from core.fml import edits
from core.fml import model as m


@pytest.fixture
def doc(story):
    return story("demo.fml")


def _check_reversible(doc, command):
    before = copy.deepcopy(doc)
    stack = CommandStack()
    stack.push(command)
    after = copy.deepcopy(doc)
    assert doc != before
    stack.undo()
    assert doc == before
    assert fml.parse(fml.dumps(doc)) == before
    stack.redo()
    assert doc == after
    return after


def test_add_a_move_into_a_container_thesis_figure_3_9(doc):
    par = doc.story.children[1].children[0]
    new = m.Hdmv(type="0", val="30")
    after = _check_reversible(doc, edits.AddNode(doc, par, new))
    assert after.story.children[1].children[0].children[-1] == new
    timeline = fml.resolve(doc)
    assert any(mv.node is new for mv in timeline.moves)


def test_add_at_an_index_and_add_a_container(doc):
    act = doc.story.children[0]
    seq = m.Seq(children=[m.Nop(duration="100")], repeat="2")
    _check_reversible(doc, edits.AddNode(doc, act, seq, index=0))
    assert act.children[0] is seq


def test_remove_a_move_and_a_container(doc):
    par = doc.story.children[1].children[0]
    _check_reversible(doc, edits.RemoveNode(doc, par.children[0]))
    _check_reversible(doc, edits.RemoveNode(doc, doc.story.children[2].children[0]))


def test_move_a_node_between_containers_and_within_one(doc):
    par = doc.story.children[1].children[0]
    inner_seq = par.children[1]
    talk = par.children[0]
    _check_reversible(doc, edits.MoveNode(doc, talk, inner_seq, 0))
    _check_reversible(doc, edits.MoveNode(doc, par.children[-1], par, 0))
    _check_reversible(doc, edits.MoveNode(doc, inner_seq, doc.story.children[0]))


def test_set_and_remove_attributes_and_behaviour_parameters(doc):
    par = doc.story.children[1].children[0]
    hdmv = par.children[1].children[0]
    _check_reversible(doc, edits.SetAttribute(doc, hdmv, "val", "25"))
    _check_reversible(doc, edits.SetAttribute(doc, hdmv, "begin", "1.5s"))     # new attribute
    _check_reversible(doc, edits.RemoveAttribute(doc, hdmv, "duration"))
    behaviour = doc.story.children[0].children[0]
    _check_reversible(doc, edits.SetAttribute(doc, behaviour, "who", "you"))
    template_expr = doc.model.templates["greet"].children[0].children[1]
    _check_reversible(doc, edits.SetAttribute(doc, template_expr, "duration", "{smile}"))  # a placeholder


def test_set_talk_text(doc):
    talk = doc.story.children[1].children[0].children[0]
    _check_reversible(doc, edits.SetTalkText(doc, talk, "  Something   new "))
    assert talk.text == "Something new"


@pytest.mark.parametrize("make, message", [
    (lambda d: edits.SetAttribute(d, d.story.children[1].children[0].children[1].children[0], "val", "far"),
     "not a number"),
    (lambda d: edits.SetAttribute(d, d.story.children[1].children[0], "speed", "2"), "no attribute 'speed'"),
    (lambda d: edits.SetAttribute(d, d.story.children[1].children[0], "begin", "{x}"), "bad time value"),
    (lambda d: edits.SetAttribute(d, d.story.children[1].children[0], "repeat", "-2"), "numeric repeat"),
    (lambda d: edits.RemoveAttribute(d, d.story.children[2].children[0], "ev_name"), "cannot be removed"),
    (lambda d: edits.AddNode(d, d.story.children[0], m.Act()), "cannot go into <act>"),
    (lambda d: edits.AddNode(d, d.model, m.Talk(text="x")), "cannot go into <model>"),
    (lambda d: edits.MoveNode(d, d.story.children[1].children[0], d.story.children[1].children[0].children[1]),
     "into itself"),
    (lambda d: edits.RemoveNode(d, d.story), "cannot be removed"),
    (lambda d: edits.SetTalkText(d, d.story.children[1].children[0].children[0], "   "), "needs some text"),
])
def test_invalid_edits_are_refused_before_changing_anything(doc, make, message):
    before = copy.deepcopy(doc)
    with pytest.raises(ShowFaceError, match=message):
        make(doc)
    assert doc == before


def test_listeners_hear_every_edit_and_undo(doc):
    heard = []
    unsubscribe = doc.subscribe(lambda d, what: heard.append((d.revision, what)))
    stack = CommandStack()
    talk = doc.story.children[1].children[0].children[0]
    stack.push(edits.SetTalkText(doc, talk, "Hi"))
    stack.undo()
    assert heard == [(1, "edit talk text"), (2, "edit talk text")]
    unsubscribe()
    stack.redo()
    assert len(heard) == 2 and doc.revision == 3


def test_find_and_path_of_agree_with_timeline_paths(doc):
    timeline = fml.resolve(doc)
    for mv in timeline.moves:
        node = edits.find(doc, mv.path)
        if "/behaviour" in mv.path:
            assert isinstance(node, m.Behaviour)
        else:
            assert node is mv.node and edits.path_of(doc, node) == mv.path
    with pytest.raises(ShowFaceError):
        edits.find(doc, "/fml/story/act[9]")

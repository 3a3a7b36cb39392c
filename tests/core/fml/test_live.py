"""A playing document: events set at run time and edits re-resolve the timeline."""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import core.fml as fml
from core.commands import CommandStack
from core.errors import ShowFaceError
from core.fml import edits
from core.fml import model as m
from core.fml.live import LiveTimeline
from tests.core.fml.test_roundtrip import documents


def test_setting_the_event_resumes_a_waiting_story(story):
    live = LiveTimeline(story("fig3-6-decision.fml"))
    heard = []
    live.subscribe(heard.append)
    assert live.timeline.pending == {"event": "user", "at_ms": 0}
    timeline = live.set_event("user", 1, 2500)
    assert timeline.pending is None and heard == [timeline]
    assert [(mv.text, mv.start_ms) for mv in timeline.moves] == [("Bye", 2500)]
    with pytest.raises(ShowFaceError, match="declares no event"):
        live.set_event("nobody", 1, 0)


def test_an_edit_while_playing_updates_the_timeline(story):
    doc = story("fig3-7-static.fml")
    live = LiveTimeline(doc)
    before = len(live.timeline.moves)
    seq = doc.story.children[0].children[0]
    stack = CommandStack()
    stack.push(edits.SetAttribute(doc, seq, "repeat", "3"))
    assert len(live.timeline.moves) == before // 2 * 3
    stack.undo()
    assert len(live.timeline.moves) == before
    live.close()
    stack.redo()
    assert len(live.timeline.moves) == before     # closed: no longer listening


def _containers(doc):
    return [n for n in doc.walk() if isinstance(n, (m.Act, m.Seq, m.Par, m.Excl))]


def _story_nodes(doc):
    return [n for n in doc.walk() if isinstance(n, m.STORY_ITEMS) and doc.parent_of(n) is not None
            and not isinstance(doc.parent_of(n), m.Template)]


@settings(max_examples=40, deadline=None)
@given(documents(), st.data())
def test_any_sequence_of_edits_undoes_back_to_the_original(doc, data):
    import copy
    original = copy.deepcopy(doc)
    stack = CommandStack()
    for _ in range(data.draw(st.integers(1, 6))):
        nodes, boxes = _story_nodes(doc), _containers(doc)
        op = data.draw(st.sampled_from(["add", "remove", "move", "attr", "text"]))
        try:
            if op == "add" and boxes:
                box = data.draw(st.sampled_from(boxes))
                stack.push(edits.AddNode(doc, box, m.Nop(duration="10", ev_val="0"),
                                         data.draw(st.integers(0, len(box.children)))))
            elif op == "remove" and nodes:
                stack.push(edits.RemoveNode(doc, data.draw(st.sampled_from(nodes))))
            elif op == "move" and nodes and boxes:
                stack.push(edits.MoveNode(doc, data.draw(st.sampled_from(nodes)),
                                          data.draw(st.sampled_from(boxes)), 0))
            elif op == "attr" and nodes:
                node = data.draw(st.sampled_from(nodes))
                name = data.draw(st.sampled_from(["begin", "duration", "end", "ev_val"]))
                value = data.draw(st.sampled_from([None, "120", "2s"]))
                stack.push(edits.SetAttribute(doc, node, name, value))
            elif op == "text":
                talks = [n for n in nodes if isinstance(n, m.Talk)]
                if talks:
                    stack.push(edits.SetTalkText(doc, data.draw(st.sampled_from(talks)), "changed"))
        except ShowFaceError:
            pass      # a refused edit (e.g. moving a container into itself) changes nothing
    while stack.undo():
        pass
    assert doc == original
    assert fml.dumps(doc) == fml.dumps(original)

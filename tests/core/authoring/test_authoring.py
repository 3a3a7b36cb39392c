"""The timeline's editing logic on real stories, without Qt: layout, snapping, drag/resize/
split/delete/add as commands that undo exactly, and XML that parses back to the same model."""
from __future__ import annotations

import pytest

from core.authoring import block_edits as be
from core.authoring.commands import ReplaceContent
from core.authoring.layout import MAIN, layout
from core.authoring.palette import add_block, new_behaviour, new_move
from core.authoring.snapping import snap, snap_span
from core.commands import CommandStack
from core.errors import ShowFaceError
from core.fml import dumps, load, parse, resolve
from core.fml import model as m


@pytest.fixture
def demo(assets):
    return load(assets / "stories" / "demo.fml")


def _block(lay, kind, text=None, lane=MAIN):
    return next(b for b in lay.blocks if b.kind == kind and b.lane == lane
                and (text is None or text in b.label))


def test_layout_tracks_acts_groups_lanes(demo):
    lay = layout(demo)
    assert [s.act for s in lay.sections] == [0, 1, 2]
    assert all(a.end_ms <= b.start_ms + 1e-6 for a, b in zip(lay.sections, lay.sections[1:]))
    tracks = {b.track for b in lay.blocks}
    assert {"speech", "expression", "head"} <= tracks
    labels = {ln.label: ln.state for ln in lay.lanes}
    assert labels == {"mood = 0": "not taken", "mood = 1": "taken"}
    sad = _block(lay, "talk", "sad", lane=next(ln.key for ln in lay.lanes if ln.ev_val == "0"))
    happy = _block(lay, "talk", "nice", lane=next(ln.key for ln in lay.lanes if ln.ev_val == "1"))
    assert sad.start_ms == pytest.approx(happy.start_ms)    # both branches at the excl's place
    repeated = [b for b in lay.blocks if b.kind == "hdmv" and "pitch" in b.label]
    assert [b.iteration for b in repeated] == [0, 1]
    assert any(g.label == "seq ×2" for g in lay.groups)
    greet = _block(lay, "talk", "Hello")
    assert not greet.editable and isinstance(greet.node, m.Behaviour)


def test_waiting_excl_shows_every_branch(assets):
    doc = load(assets / "stories" / "fig3-6-decision.fml")
    lay = layout(doc)
    assert lay.pending == {"event": "user", "at_ms": 0.0}
    assert sorted(ln.state for ln in lay.lanes) == ["waiting", "waiting"]
    assert {b.label for b in lay.blocks} == {"Hello", "Bye"}
    chosen = layout(doc, events=[("user", "1", 0.0)])
    assert {ln.ev_val: ln.state for ln in chosen.lanes} == {"0": "not taken", "1": "taken"}


def test_snap_to_frames_and_edges():
    assert snap(1013.0, 25) == 1000.0
    assert snap(1013.0, 25, edges=[1017.0], tolerance_ms=10) == 1017.0
    assert snap(1013.0, 25, edges=[1100.0], tolerance_ms=10) == 1000.0
    assert snap(-50, 25) == 0.0
    start, end = snap_span(995.0, 1495.0, 25, edges=[1500.0], tolerance_ms=10)
    assert (start, end) == (1000.0, 1500.0)


def test_move_and_resize_write_smil_attributes(demo):
    stack = CommandStack()
    before = dumps(demo)
    lay = layout(demo)
    expr = _block(lay, "expr", "surprise")
    stack.push(be.move_block(demo, expr, expr.start_ms + 400))
    assert expr.node.begin == "1900"
    moved = _block(layout(demo), "expr", "surprise")
    assert moved.start_ms == pytest.approx(expr.start_ms + 400)
    assert moved.end_ms - moved.start_ms == pytest.approx(expr.end_ms - expr.start_ms)
    talk = _block(layout(demo), "talk", "ShowFace")
    stack.push(be.resize_block(demo, talk, "end", talk.start_ms + 4000))
    assert talk.node.duration == "4000"
    stretched = resolve(demo)
    mv = next(x for x in stretched.moves if x.text == talk.node.text)
    assert mv.end_ms - mv.start_ms == pytest.approx(4000)
    left = _block(layout(demo), "expr", "surprise")
    stack.push(be.resize_block(demo, left, "start", left.start_ms - 200))
    again = _block(layout(demo), "expr", "surprise")
    assert again.start_ms == pytest.approx(left.start_ms - 200)
    assert again.end_ms == pytest.approx(left.end_ms)
    while stack.undo():
        pass
    assert dumps(demo) == before


def test_split_and_delete(demo):
    stack = CommandStack()
    before = dumps(demo)
    talk = _block(layout(demo), "talk", "ShowFace")
    mid = (talk.start_ms + talk.end_ms) / 2
    stack.push(be.split_block(demo, talk, mid))
    texts = [b.label for b in layout(demo).blocks if b.kind == "talk" and b.lane == MAIN]
    assert "I am ShowFace. I can turn my head and nod." not in texts
    halves = [t for t in texts if t in talk.label]
    assert " ".join(halves) == talk.label            # the words, in order, in two talks
    parse(dumps(demo))                               # still valid FML
    hd = _block(layout(demo), "hdmv", "yaw")
    stack.push(be.split_block(demo, hd, hd.start_ms + 400))
    yaws = [b for b in layout(demo).blocks if b.kind == "hdmv" and "yaw" in b.label]
    assert [round(b.end_ms - b.start_ms) for b in yaws] == [400, 800]
    stack.push(be.delete_block(demo, _block(layout(demo), "expr", "surprise")))
    assert not [b for b in layout(demo).blocks if "surprise" in b.label]
    with pytest.raises(ShowFaceError):
        be.delete_block(demo, _block(layout(demo), "talk", "Hello"))   # from a template
    while stack.undo():
        pass
    assert dumps(demo) == before


def test_build_story_from_palette_round_trips():
    doc = m.Document()
    stack = CommandStack()
    stack.push(add_block(doc, layout(doc), new_move("talk"), 0))
    stack.push(add_block(doc, layout(doc), new_move("expr"), 400))
    stack.push(add_block(doc, layout(doc), new_move("hdmv"), 2000))   # past the end: same act
    tl = resolve(doc)
    starts = {mv.kind: mv.start_ms for mv in tl.moves}
    assert starts == {"talk": 0.0, "expr": 400.0, "hdmv": 2000.0}
    again = parse(dumps(doc))
    assert again == doc
    assert resolve(again).to_json() == tl.to_json()


def test_add_into_branch_and_behaviour(demo):
    stack = CommandStack()
    lay = layout(demo)
    lane = next(ln for ln in lay.lanes if ln.ev_val == "0")
    start = min(b.start_ms for b in lay.blocks if b.lane == lane.key)
    stack.push(add_block(demo, lay, new_move("hdmv"), start + 300, lane.key))
    alt = layout(demo, events=[("mood", "0", 0.0)])
    hd = [b for b in alt.blocks if b.lane == lane.key and b.kind == "hdmv"]
    assert len(hd) == 1 and hd[0].start_ms == pytest.approx(start + 300)
    stack.push(add_block(demo, layout(demo), new_behaviour(demo, "greet"), 2000))
    beh = [n for n in demo.walk() if isinstance(n, m.Behaviour)]
    assert len(beh) == 2 and beh[1].params == {"smile": "70", "who": "everyone"}
    assert any(b.label == "Hello, everyone!" and b.start_ms == pytest.approx(2000)
               for b in layout(demo).blocks)
    parse(dumps(demo))


def test_replace_content_undo(demo):
    before = dumps(demo)
    other = parse(before.replace("Have a nice day.", "Good night."))
    stack = CommandStack()
    heard = []
    demo.subscribe(lambda d, what: heard.append(what))
    stack.push(ReplaceContent(demo, other))
    assert "Good night." in dumps(demo) and heard == ["edit XML"]
    stack.undo()
    assert dumps(demo) == before


def test_move_a_block_into_a_branch_and_back(demo):
    from core.authoring.palette import move_to_lane
    stack = CommandStack()
    before = dumps(demo)
    lay = layout(demo)
    lane = next(ln for ln in lay.lanes if ln.ev_val == "0")
    start = min(b.start_ms for b in lay.blocks if b.lane == lane.key)
    expr = _block(lay, "expr", "surprise")
    stack.push(move_to_lane(demo, lay, expr, start + 200, lane.key))
    alt = layout(demo, events=[("mood", "0", 0.0)])
    moved = next(b for b in alt.blocks if "surprise" in b.label)
    assert moved.lane == lane.key and moved.start_ms == pytest.approx(start + 200)
    shown = [b for b in layout(demo).blocks if "surprise" in b.label]
    assert [b.lane for b in shown] == [lane.key]          # drawn in its lane, not played (mood 1)
    stack.push(move_to_lane(demo, alt, moved, 2000, MAIN))
    back = _block(layout(demo), "expr", "surprise")
    assert back.lane == MAIN and back.start_ms == pytest.approx(2000)
    parse(dumps(demo))
    while stack.undo():
        pass
    assert dumps(demo) == before


def test_resize_group_sets_its_round_length(demo):
    stack = CommandStack()
    lay = layout(demo)
    rep = next(g for g in lay.groups if g.label == "seq ×2")
    stack.push(be.resize_group(demo, rep, rep.start_ms + 1600))
    assert rep.node.duration == "800"                # two rounds of 800 ms
    after = next(g for g in layout(demo).groups if g.path == rep.path)
    assert after.end_ms - after.start_ms == pytest.approx(1600)
    pitches = [b for b in layout(demo).blocks if "pitch" in b.label]
    assert pitches[1].start_ms - pitches[0].start_ms == pytest.approx(800)
    beh = next(g for g in lay.groups if g.kind == "behaviour")
    with pytest.raises(ShowFaceError):
        be.resize_group(demo, beh, beh.end_ms + 500)
    stack.undo()
    assert rep.node.duration is None

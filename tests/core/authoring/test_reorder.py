"""Reordering by dragging, without Qt: a block passing a neighbour in a seq changes places
with it, one not passing it gets a new begin; a block dropped on a seq's or par's bar moves
into it; every command undoes exactly."""
from __future__ import annotations

import pytest

from core.authoring.layout import layout
from core.authoring.reorder import drop_block, drop_group, insertion_index, move_into
from core.errors import ShowFaceError
from core.fml import dumps, parse, resolve
from core.fml import model as m

STORY = """<fml><model><param name="fps" val="25"/></model><story><act><par>
  <seq>
    <nop duration="1000"/>
    <expr type="smile" val="50" duration="800"/>
    <hdmv type="yaw" val="10" begin="200" duration="600"/>
  </seq>
  <seq begin="100"><expr type="anger" val="40" duration="500"/></seq>
  <expr type="surprise" val="30" begin="2000" duration="400"/>
</par></act></story></fml>"""


@pytest.fixture
def doc():
    return parse(STORY)


def _block(lay, label):
    return next(b for b in lay.blocks if label in b.label)


def _order(doc):
    return [c.TAG + (f" {c.type}" if getattr(c, "type", None) else "")
            for c in doc.story.children[0].children[0].children[0].children]


def test_passing_a_neighbour_reorders_and_undo_restores(doc):
    before = dumps(doc)
    lay = layout(doc)
    smile = _block(lay, "smile 50")                       # 1000-1800 ms, between the nop and yaw
    command = drop_block(doc, lay, smile, 0.0)            # its middle before the nop's middle
    assert "before 'pause'" in command.label
    command.do()
    assert _order(doc) == ["expr smile", "nop", "hdmv yaw"]
    moved = layout(doc)
    assert _block(moved, "smile 50").start_ms == 0.0      # a seq plays it first now
    assert _block(moved, "pause").start_ms == pytest.approx(800.0)
    assert smile.node.begin is None                       # no begin was written
    command.undo()
    assert dumps(doc) == before


def test_a_small_drag_shifts_begin_and_keeps_the_order(doc):
    lay = layout(doc)
    smile = _block(lay, "smile 50")
    command = drop_block(doc, lay, smile, smile.start_ms + 120)
    command.do()
    assert _order(doc) == ["nop", "expr smile", "hdmv yaw"]
    assert smile.node.begin == "120"


def test_dragging_past_the_last_sibling_puts_it_at_the_end_with_its_pause(doc):
    lay = layout(doc)
    pause = _block(lay, "pause")
    drop_block(doc, lay, pause, 2600.0).do()
    assert _order(doc) == ["expr smile", "hdmv yaw", "nop"]
    yaw = _block(layout(doc), "yaw")
    assert yaw.start_ms == pytest.approx(800 + 200)      # its begin (a pause) went with it


def test_moves_in_a_par_only_change_begin(doc):
    lay = layout(doc)
    surprise = _block(lay, "surprise")
    drop_block(doc, lay, surprise, 100.0).do()
    assert surprise.node.begin == "100"


def test_a_group_reorders_in_an_act_like_a_block():
    doc = parse("<fml><story><act><seq><nop duration='400'/></seq><par><nop duration='900'/>"
                "</par></act></story></fml>")
    lay = layout(doc)
    par = next(g for g in lay.groups if g.kind == "par")
    drop_group(doc, lay, par, 0.0).do()
    assert [c.TAG for c in doc.story.children[0].children] == ["par", "seq"]


def test_drop_on_a_seq_bar_moves_the_block_into_it_at_its_time(doc):
    before = dumps(doc)
    lay = layout(doc)
    surprise = _block(lay, "surprise")
    first_seq = next(g for g in lay.groups if g.path.endswith("par/seq[1]"))
    command = move_into(doc, lay, surprise, first_seq, 900.0)   # middle at 1100: after the nop
    command.do()
    assert _order(doc) == ["nop", "expr surprise", "expr smile", "hdmv yaw"]
    assert surprise.node.begin is None
    resolve(doc)
    again = parse(dumps(doc))
    assert again == doc
    command.undo()
    assert dumps(doc) == before


def test_drop_on_a_par_bar_starts_it_at_the_drop_time():
    doc = parse("<fml><story><act><seq><par><nop duration='1000'/></par>"
                "<expr type='smile' val='20' begin='300' duration='200'/></seq></act></story></fml>")
    lay = layout(doc)
    smile = _block(lay, "smile")
    par = next(g for g in lay.groups if g.kind == "par")
    move_into(doc, lay, smile, par, 400.0).do()
    inner = doc.story.children[0].children[0].children[0]
    assert isinstance(inner, m.Par) and inner.children[-1] is smile.node
    assert smile.node.begin == "400"
    assert _block(layout(doc), "smile").start_ms == pytest.approx(400.0)


def test_refused_drops(doc):
    lay = layout(doc)
    yaw = _block(lay, "yaw")
    own = next(g for g in lay.groups if g.path.endswith("par/seq[1]"))
    with pytest.raises(ShowFaceError):           # its own seq, where it already is
        move_into(doc, lay, yaw, own, yaw.start_ms)
    excl_doc = parse("<fml><model><event name='e' val='1'/></model><story><act><excl ev_name='e'>"
                     "<nop ev_val='1' duration='300'/></excl><nop duration='200'/></act></story></fml>")
    lay = layout(excl_doc)
    excl = next(g for g in lay.groups if g.kind == "excl")
    loose = next(b for b in lay.blocks if b.lane == "main")
    with pytest.raises(ShowFaceError, match="branch"):
        move_into(excl_doc, lay, loose, excl, 0.0)


def test_insertion_index_counts_middles(doc):
    lay = layout(doc)
    seq = doc.story.children[0].children[0].children[0]
    assert insertion_index(lay, seq.children, None, 0.0) == 0
    assert insertion_index(lay, seq.children, None, 1500.0) == 2     # past the nop and smile middles
    assert insertion_index(lay, seq.children, None, 99999.0) == 3


def test_a_later_round_of_a_repeat_reorders_like_the_first():
    doc = parse("<fml><story><act><seq repeat='2'><nop duration='400'/>"
                "<expr type='smile' val='20' duration='400'/></seq></act></story></fml>")
    lay = layout(doc)
    second = next(b for b in lay.blocks if b.kind == "expr" and b.iteration == 1)   # 1200-1600
    assert second.start_ms == pytest.approx(1200)
    assert drop_block(doc, lay, second, 1240).label == "move <expr>"       # a small shift: begin
    command = drop_block(doc, lay, second, 800)                            # past round 2's nop
    assert "before 'pause'" in command.label
    command.do()
    assert [c.TAG for c in doc.story.children[0].children[0].children] == ["expr", "nop"]

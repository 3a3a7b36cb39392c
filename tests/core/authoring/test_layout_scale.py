"""Laying out a long story stays linear: the branches not taken of many excls on the same
event are laid out from one alternative resolution (not one per excl), and the lanes and blocks
are the same as laying out each act alone."""
from __future__ import annotations

from core.authoring import layout as layout_module
from core.authoring.layout import layout
from core.bench.fml import generated_story
from core.fml import parse


def test_untaken_branches_share_their_alternative_resolution(monkeypatch):
    doc = parse(generated_story(140))                   # 20 acts, each with an excl on "pick"
    calls = []
    real = layout_module.resolve
    monkeypatch.setattr(layout_module, "resolve", lambda *a, **k: calls.append(1) or real(*a, **k))
    lay = layout(doc)
    assert len([lane for lane in lay.lanes if lane.state == "not taken"]) == 20
    assert len(calls) <= 4                               # the story, its display, one alternative


def test_a_long_layout_agrees_with_each_act_alone():
    text = generated_story(70)                          # 10 acts
    lay = layout(parse(text))
    head, acts = text.split("<story>")
    one = layout(parse(head + "<story>" + acts[:acts.index("</act>") + 6] + "</story></fml>"))
    first = [(b.label, b.lane, b.start_ms, b.end_ms) for b in lay.blocks if "act[1]/" in b.path]
    alone = [(b.label, b.lane.replace("/act/", "/act[1]/"), b.start_ms, b.end_ms)
             for b in one.blocks]
    assert sorted(first) == sorted(alone)
    assert [(ln.label, ln.state) for ln in lay.lanes][:2] == [(ln.label, ln.state) for ln in one.lanes]

"""Template editing as commands on the bundled demo story: create, fill, rename (behaviours
follow), make from a story block (the story plays the same), parameters, delete (refused while
recalled); each undoes exactly and the XML parses back to the same model."""
from __future__ import annotations

import pytest

from core.authoring import template_edits as te
from core.errors import ShowFaceError
from core.fml import dumps, load, parse, resolve
from core.fml import model as m


@pytest.fixture
def demo(assets):
    return load(assets / "stories" / "demo.fml")


def _moves(doc):
    return [(mv.kind, round(mv.start_ms), round(mv.end_ms)) for mv in resolve(doc).moves]


def _roundtrip(doc):
    again = parse(dumps(doc))
    assert again == doc
    return again


def test_new_template_fill_and_use(demo):
    before = dumps(demo)
    new = te.new_template(demo)
    new.do()
    template = demo.model.templates["template"]
    assert isinstance(template.children[0], m.Par)
    te.add_part(demo, template.children[0], "talk").do()
    te.add_part(demo, template.children[0], "expr").do()
    assert [c.TAG for c in template.children[0].children] == ["talk", "expr"]
    _roundtrip(demo)
    with pytest.raises(ShowFaceError, match="not part of a template"):
        te.add_part(demo, demo.story.children[1].children[0], "talk")
    assert te.free_name(demo) == "template2"
    with pytest.raises(ShowFaceError, match="already"):
        te.new_template(demo, "greet")
    with pytest.raises(ShowFaceError, match="not a template name"):
        te.new_template(demo, "two words")
    new.undo()
    assert "template" not in demo.model.templates
    assert dumps(demo).count("<template") == before.count("<template")


def test_rename_renames_every_use(demo):
    plays = _moves(demo)
    command = te.rename_template(demo, demo.model.templates["greet"], "welcome")
    command.do()
    assert set(demo.model.templates) == {"welcome"}
    assert all(b.name == "welcome" for b in te.uses(demo, "welcome")) and te.uses(demo, "welcome")
    assert _moves(demo) == plays
    _roundtrip(demo)
    command.undo()
    assert set(demo.model.templates) == {"greet"} and te.uses(demo, "greet")
    assert te.rename_template(demo, demo.model.templates["greet"], "greet") is None


def test_delete_is_refused_while_recalled(demo):
    greet = demo.model.templates["greet"]
    with pytest.raises(ShowFaceError, match="recalled by 1 behaviour"):
        te.delete_template(demo, greet)
    te.new_template(demo, "spare").do()
    command = te.delete_template(demo, demo.model.templates["spare"])
    command.do()
    assert "spare" not in demo.model.templates
    command.undo()
    assert "spare" in demo.model.templates


def test_template_from_a_story_block_plays_the_same(demo):
    plays = _moves(demo)
    before = dumps(demo)
    seq = demo.story.children[1].children[0].children[1]          # <seq begin="300"> of head moves
    assert isinstance(seq, m.Seq) and seq.begin == "300"
    command = te.template_from(demo, seq, "nod")
    command.do()
    assert "nod" in demo.model.templates
    assert demo.model.templates["nod"].children[0].begin is None
    place = demo.story.children[1].children[0].children[1]
    assert isinstance(place, m.Seq) and place.begin == "300"
    assert isinstance(place.children[0], m.Behaviour) and place.children[0].name == "nod"
    assert _moves(demo) == plays                                   # the story plays as before
    _roundtrip(demo)
    command.undo()
    assert dumps(demo) == before


def test_make_parameter_keeps_each_use(demo):
    plays = _moves(demo)
    expr = demo.model.templates["greet"].children[0].children[1]
    command = te.make_parameter(demo, expr, "duration", "length")
    command.do()
    assert expr.duration == "{length}"
    assert te.uses(demo, "greet")[0].params["length"] == "1200"
    assert _moves(demo) == plays
    _roundtrip(demo)
    with pytest.raises(ShowFaceError, match="already"):
        te.make_parameter(demo, expr, "type", "who")
    command.undo()
    assert expr.duration == "1200" and "length" not in te.uses(demo, "greet")[0].params


def test_shift_and_remove_parts(demo):
    par = demo.model.templates["greet"].children[0]
    talk, expr = par.children
    te.shift_part(demo, expr, -1).do()
    assert par.children == [expr, talk]
    assert te.shift_part(demo, expr, -1) is None
    te.remove_part(demo, talk).do()
    assert par.children == [expr]
    with pytest.raises(ShowFaceError):
        te.remove_part(demo, demo.story.children[1].children[0])


def test_behaviours_keep_in_step_with_the_placeholders(demo):
    par = demo.model.templates["greet"].children[0]
    use = te.uses(demo, "greet")[0]
    command = te.remove_part(demo, par.children[0])          # the talk with {who}
    command.do()
    assert use.params == {"smile": "70"}                     # who is no longer asked for
    _roundtrip(demo)                                          # (the checks refuse an unused one)
    command.undo()
    assert use.params == {"who": "everyone", "smile": "70"}
    from core.fml.edits import SetTalkText
    talk = par.children[0]
    edit = te.in_step(demo, talk, SetTalkText(demo, talk, "{line}"), "text", talk.text, "{line}")
    edit.do()
    assert use.params == {"smile": "70", "line": "Hello, everyone!"}   # what it said before
    _roundtrip(demo)
    edit.undo()
    assert use.params == {"who": "everyone", "smile": "70"}


def test_a_block_from_a_behaviour_leads_to_its_template_part(demo):
    from core.authoring.layout import layout
    lay = layout(demo)
    hello = next(b for b in lay.blocks if b.label == "Hello, everyone!")
    template, part = te.part_at(demo, hello.path)
    assert template.name == "greet" and part is template.children[0].children[0]
    smile = next(b for b in lay.blocks if b.label == "smile 70")
    assert te.part_at(demo, smile.path)[1] is template.children[0].children[1]
    own = next(b for b in lay.blocks if "ShowFace" in b.label)
    assert te.part_at(demo, own.path) is None


PARAM_STORY = """<fml><model><template name="greet"><par><talk>Hello</talk>
<hdmv type="yaw" val="10" duration="400"/></par></template></model>
<story><act><behaviour name="greet"/><behaviour name="greet"/></act></story></fml>"""


@pytest.mark.parametrize("param", ["begin", "end", "duration"])
def test_a_parameter_named_like_a_time_attribute_holds_any_text(param):
    """A behaviour's attributes other than name and ev_val are parameters (the parser reads
    `<behaviour name="greet" end="Bye"/>` so): the value is not checked as a time."""
    from core.fml import dumps, parse
    doc = parse(PARAM_STORY)
    before = dumps(doc)
    talk = doc.model.templates["greet"].children[0].children[0]
    command = te.make_parameter(doc, talk, "text", param)
    command.do()
    assert talk.text == "{" + param + "}"
    assert [b.params for b in te.uses(doc, "greet")] == [{param: "Hello"}] * 2
    assert parse(dumps(doc)) == doc
    use = te.uses(doc, "greet")[1]
    edit = te.set_parameter(doc, use, param, "Good morning")
    edit.do()
    assert use.params[param] == "Good morning" and parse(dumps(doc)) == doc
    edit.undo()
    command.undo()
    assert dumps(doc) == before


def test_renaming_a_template_recalled_many_times_asks_no_parents(monkeypatch):
    """Each behaviour's new name is the template's, checked once: asking every behaviour for
    its parents (to know whether it is in a template) made a long story's rename quadratic."""
    from core.bench.fml import generated_story
    doc = parse(generated_story(350))                    # 50 behaviours recall "nod"
    before = dumps(doc)
    calls = []
    real = m.Document.parent_of
    monkeypatch.setattr(m.Document, "parent_of", lambda self, n: calls.append(1) or real(self, n))
    command = te.rename_template(doc, doc.model.templates["nod"], "nod_again")
    assert len(calls) <= 2
    command.do()
    assert len(te.uses(doc, "nod_again")) == 50 and not te.uses(doc, "nod")
    assert parse(dumps(doc)) == doc
    command.undo()
    assert dumps(doc) == before

"""Writer round-trips: parse -> write -> parse gives an equal model, for the thesis figures and
for hypothesis-generated documents using every element and attribute."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import core.fml as fml
from core.fml import model as m
from core.paths import ASSETS


def test_bundled_stories_round_trip():
    for path in (ASSETS / "stories").glob("*.fml"):
        doc = fml.load(path)
        again = fml.parse(fml.dumps(doc))
        assert again == doc, path
        assert fml.dumps(again) == fml.dumps(doc)


def test_save_is_atomic_and_loads_back(tmp_path):
    doc = fml.load(ASSETS / "stories" / "demo.fml")
    target = tmp_path / "out" / "demo.fml"
    fml.save(doc, target)
    assert fml.load(target) == doc
    assert [p.name for p in target.parent.iterdir()] == ["demo.fml"]   # no temporary left


def test_equality_sees_a_changed_value_but_not_positions():
    a = fml.parse("<fml><story><act><nop duration='5'/></act></story></fml>")
    b = fml.parse("<fml>\n\n<story><act>\n   <nop duration='5'/></act></story></fml>")
    assert a == b
    b.story.children[0].children[0].duration = "6"
    assert a != b


# ------------------------------------------------------------------ generated documents

plain = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cc", "Cs", "Zl", "Zp")),
                min_size=1, max_size=12)
words = plain.map(lambda s: " ".join(s.split())).filter(bool)
ident = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True)
clock = st.sampled_from(["0", "250", "1.5s", "250ms", "2min", "00:01.5", "3000", "40.5"])
opt_clock = st.none() | clock
ev_val = st.none() | st.sampled_from(["0", "1", "2", "a&b"])


def timed(cls, **extra):
    return st.builds(cls, begin=opt_clock, duration=opt_clock, end=opt_clock, ev_val=ev_val, **extra)


moves = st.one_of(
    timed(m.Talk, text=words),
    timed(m.Expr, type=st.sampled_from(["smile", "anger", "surprise", "sadness", "fear", "disgust",
                                        "normal", "joy"]),
          val=st.none() | st.integers(0, 100).map(str)),
    timed(m.Hdmv, type=st.sampled_from(["yaw", "pitch", "roll", "0", "1", "2"]),
          val=st.integers(-90, 90).map(str)),
    timed(m.Fap, type=st.integers(1, 68).map(str), val=st.integers(-999, 999).map(str)),
    timed(m.Nop),
    st.builds(m.Behaviour, name=st.just("greet"), ev_val=ev_val,
              params=st.fixed_dictionaries({"who": words})),
)
repeat = st.none() | st.sampled_from(["0", "1", "2", "loops"])


def containers(children):
    kids = st.lists(children, max_size=4)
    return st.one_of(
        st.builds(m.Seq, children=kids, begin=opt_clock, duration=opt_clock, end=opt_clock,
                  repeat=repeat, ev_val=ev_val),
        st.builds(m.Par, children=kids, begin=opt_clock, duration=opt_clock, end=opt_clock,
                  repeat=repeat, ev_val=ev_val),
        st.builds(m.Excl, children=kids, begin=opt_clock, duration=opt_clock, end=opt_clock,
                  repeat=repeat, ev_val=ev_val, ev_name=st.sampled_from(["pick", "loops"])),
    )


items = st.recursive(moves, containers, max_leaves=12)
model_items = st.lists(st.one_of(
    st.builds(m.Img, src=plain, type=st.none() | st.sampled_from(["front", "left"])),
    st.builds(m.Range, type=st.sampled_from(["left", "right", "up", "down"]),
              val=st.integers(0, 90).map(str)),
    st.builds(m.Param, name=ident.map(lambda s: "p_" + s), val=plain),
    st.builds(m.Character, name=words),
    st.builds(m.Sound, src=plain),
), max_size=5)


def _fix_excl_choices(node: m.Node, k: int = 0) -> None:
    for i, child in enumerate(getattr(node, "children", [])):
        if isinstance(node, m.Excl) and child.ev_val is None:
            child.ev_val = str(i % 3)
        _fix_excl_choices(child)


@st.composite
def documents(draw) -> m.Document:
    template = m.Template(name="greet", children=[m.Seq(children=[m.Talk(text="Hello {who}")])])
    events = [m.Event(name="pick", val=draw(st.sampled_from(["-1", "0", "1"]))),
              m.Event(name="loops", val=draw(st.sampled_from(["0", "1", "2"])))]
    model = m.Model(children=draw(model_items) + events + [template])
    acts = [m.Act(children=draw(st.lists(items, max_size=4))) for _ in range(draw(st.integers(0, 3)))]
    doc = m.Document(model=model, story=m.Story(children=acts))
    for act in acts:
        _fix_excl_choices(act)
    return doc


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents())
def test_generated_documents_round_trip(doc):
    text = fml.dumps(doc)
    again = fml.parse(text)
    assert again == doc
    assert fml.dumps(again) == text
    timeline = fml.resolve(again, events=[("pick", "2", 500.0)])   # and every one resolves
    starts = [mv.start_ms for mv in timeline.moves]
    assert starts == sorted(starts)
    assert all(mv.end_ms >= mv.start_ms for mv in timeline.moves)
    if timeline.pending:
        assert all(s < timeline.pending["at_ms"] for s in starts)
        assert timeline.duration_ms == timeline.pending["at_ms"]
    else:
        assert all(mv.end_ms <= timeline.duration_ms for mv in timeline.moves)

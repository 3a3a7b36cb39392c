"""Malformed input is refused with FILE:LINE:COL for each problem."""
from __future__ import annotations

import pytest

from tests.core.fml.conftest import problems_of

MODEL = '<model><event name="user" val="-1"/></model>'


def doc(story: str, model: str = MODEL) -> str:
    return f"<fml>\n{model}\n<story>\n{story}\n</story>\n</fml>"


@pytest.mark.parametrize("text, expected", [
    # bad XML
    ("<fml><story><act><talk>x</act></story></fml>", "t.fml:1:31: malformed XML"),
    ("<fml>\n  <story>\n", "t.fml:3:1: malformed XML"),
    ("<fml><story a='1' a='2'/></fml>", "t.fml:1:"),
    # unknown elements, in the story and the model, and misplaced ones
    (doc("<act>\n  <dance/>\n</act>"), "t.fml:5:3: unknown element <dance> is not allowed in <act>"),
    (doc("<act/>", "<model><img src='a'/><face/></model>"), "t.fml:2:22: unknown element <face>"),
    (doc("<talk>hi</talk>"), "t.fml:4:1: element <talk> is not allowed in <story>: expected <act>"),
    ("<fml><stroy/></fml>", "t.fml:1:6: unknown element <stroy> in <fml>"),
    ("<smil/>", "t.fml:1:1: the root element is <smil>"),
    (doc("<act><expr type='smile'><talk>x</talk></expr></act>"), "t.fml:4:25: <expr> is an empty element"),
    (doc("<act><talk>a<nop/></talk></act>"), "t.fml:4:13: <talk> holds only the text"),
    # unknown and missing attributes, stray text
    (doc("<act><talk  speed='2'>hi</talk></act>"), "t.fml:4:13: unknown attribute 'speed' on <talk>"),
    (doc("<act><seq ev_name='user'/></act>"), "t.fml:4:11: unknown attribute 'ev_name' on <seq>"),
    (doc("<act><hdmv val='3'/></act>"), "t.fml:4:6: <hdmv> needs a 'type' attribute"),
    (doc("<act/>", "<model><img type='front'/></model>"), "t.fml:2:8: <img> needs a 'src' attribute"),
    (doc("<act><seq>oops</seq></act>"), "t.fml:4:6: text 'oops' is not allowed in <seq>"),
    (doc("<act><talk>  </talk></act>"), "t.fml:4:6: <talk> is empty"),
    ('<fml version="1"/>', "t.fml:1:6: unknown attribute 'version' on <fml>"),
    # wrong attribute values
    (doc("<act><expr type='grin'/></act>"), "t.fml:4:12: <expr type>: unknown expression type 'grin'"),
    (doc("<act><expr type='smile' val='150'/></act>"), "t.fml:4:25: <expr val>: expression value '150' is outside 0..100"),
    (doc("<act><hdmv type='spin' val='3'/></act>"), "t.fml:4:12: <hdmv type>: unknown head movement type 'spin'"),
    (doc("<act><hdmv type='yaw' val='far'/></act>"), "t.fml:4:23: <hdmv val>: head angle 'far' is not a number"),
    (doc("<act><fap type='69' val='3'/></act>"), "t.fml:4:11: <fap type>: fap type '69' is not an MPEG-4 FAP number 1..68"),
    (doc("<act><fap type='0' val='3'/></act>"), "t.fml:4:11: <fap type>: fap type '0'"),
    (doc("<act><fap type='3' val='x'/></act>"), "t.fml:4:20: <fap val>: fap value 'x' is not a number"),
    (doc("<act><nop duration='3 seconds'/></act>"), "t.fml:4:11: <nop duration>: bad time value '3 seconds'"),
    (doc("<act><par begin='-5'/></act>"), "t.fml:4:11: <par begin>: bad time value '-5'"),
    (doc("<act><talk end='1:75'>x</talk></act>"), "t.fml:4:12: <talk end>: bad time value '1:75'"),
    (doc("<act/>", "<model><range type='sideways' val='3'/></model>"), "t.fml:2:15: <range type>: unknown range type"),
    (doc("<act/>", "<model><param name='fps' val='0'/></model>"), "t.fml:2:26: <param val>: fps '0' is outside"),
    # repeats
    (doc("<act><seq repeat='quit'/></act>"), "t.fml:4:11: repeat='quit' is neither a number nor a declared event"),
    (doc("<act><seq repeat='-1'/></act>"), "t.fml:4:11: repeat='-1': a numeric repeat is a whole number >= 0"),
    (doc("<act><par repeat='1.5'/></act>"), "t.fml:4:11: repeat='1.5'"),
    # excl
    (doc("<act><excl ev_name='user'><talk ev_val='0'>a</talk>\n<talk>b</talk></excl></act>"),
     "t.fml:5:1: <talk> in an <excl> needs an ev_val"),
    (doc("<act><excl ev_name='who'/></act>"), "t.fml:4:12: <excl ev_name='who'> names no declared event"),
    (doc("<act><excl><nop ev_val='1'/></excl></act>"), "t.fml:4:6: <excl> needs a 'ev_name' attribute"),
    # templates and behaviours
    (doc("<act>\n<behaviour name='wave'/></act>"), "t.fml:5:12: behaviour names no template 'wave'"),
    (doc("<act><behaviour name='t' x='1'/></act>", "<model><template name='t'><nop/></template></model>"),
     "t.fml:4:26: behaviour 't': template has no parameter 'x'"),
    (doc("<act><behaviour name='t'/></act>", "<model><template name='t'><talk>{x}</talk></template></model>"),
     "t.fml:4:6: behaviour 't' does not give template parameter 'x'"),
    (doc("<act><behaviour name='t' v='huge'/></act>",
         "<model><template name='t'><expr type='smile' val='{v}'/></template></model>"),
     "t.fml:4:6: <expr val>: expression value 'huge' is not a number (in template 't')"),
    (doc("<act/>", "<model><template name='a'><behaviour name='a'/></template></model>"),
     "t.fml:2:38: recursive templates"),
    (doc("<act/>", "<model><template name='a'><behaviour name='b'/></template>\n"
                   "<template name='b'><seq><behaviour name='a'/></seq></template></model>"),
     "t.fml:3:36: recursive templates"),
    (doc("<act/>", "<model><event name='e'/><event name='e'/></model>"), "t.fml:2:32: a second event named 'e'"),
])
def test_malformed_input_is_refused_with_line_and_column(text, expected):
    found = problems_of(text)
    assert any(p.startswith(expected) for p in found), found


def test_all_problems_are_reported_not_only_the_first():
    text = doc("<act><dance/>\n<talk rate='1'>x</talk></act>")
    found = problems_of(text)
    assert len(found) == 2 and found[0].startswith("t.fml:4:6:") and found[1].startswith("t.fml:5:7:")


def test_error_message_names_the_file_when_loading(tmp_path):
    import core.fml as fml
    from core.errors import ShowFaceError
    path = tmp_path / "broken.fml"
    path.write_text("<fml><story><act><nop begin='soon'/></act></story></fml>")
    with pytest.raises(ShowFaceError) as info:
        fml.load(path)
    assert info.value.format().startswith(f"{path}:1:23: <nop begin>: bad time value 'soon'")
    with pytest.raises(ShowFaceError, match="cannot read FML file"):
        fml.load(tmp_path / "missing.fml")


def test_multiline_start_tag_points_at_the_attribute():
    text = "<fml><story><act>\n<expr\n   type='smile'\n   val='300'/>\n</act></story></fml>"
    assert problems_of(text)[0].startswith("t.fml:4:4: <expr val>")


def test_too_deep_nesting_is_refused_not_a_crash():
    n = 80
    text = "<fml><story><act>" + "<seq>" * n + "<nop/>" + "</seq>" * n + "</act></story></fml>"
    found = problems_of(text)
    assert len(found) == 1 and "nest more than 64 deep" in found[0] and found[0].startswith("t.fml:1:")
    deeper = "<fml><story><act>" + "<seq>" * 300 + "</seq>" * 300 + "</act></story></fml>"
    assert "Excessive depth" in problems_of(deeper)[0]


def test_a_long_chain_of_templates_is_an_error_not_a_crash():
    import core.fml as fml
    from core.errors import ShowFaceError
    n = 400
    templates = "".join(f"<template name='t{i}'><seq><behaviour name='t{i + 1}'/></seq></template>"
                        for i in range(n)) + f"<template name='t{n}'><nop/></template>"
    text = f"<fml><model>{templates}</model><story><act><behaviour name='t0'/></act></story></fml>"
    try:
        doc = fml.parse(text)
    except ShowFaceError as exc:
        assert "too deeply" in exc.format()
        return
    with pytest.raises(ShowFaceError, match="too deeply"):
        fml.resolve(doc)

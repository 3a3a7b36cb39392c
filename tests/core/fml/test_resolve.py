"""Timeline resolution: containers, timing rules, repeats, events, templates."""
from __future__ import annotations

import pytest

import core.fml as fml
from core.errors import ShowFaceError
from core.fml.resolver import DEFAULT_MOVE_MS, LOOP_HORIZON_MS


class WordTiming:
    """100 ms per word: easy to reason about."""

    def duration_ms(self, text, move):
        return 100.0 * len(text.split())


def tl(story: str, model: str = "", events=None, timing=WordTiming(), fps=None):
    doc = fml.parse(f"<fml><model>{model}</model><story>{story}</story></fml>")
    return fml.resolve(doc, events=events, timing=timing, fps=fps)


def spans(timeline):
    return [(mv.kind, mv.start_ms, mv.end_ms) for mv in timeline.moves]


def test_acts_follow_each_other_and_seq_children_follow_each_other():
    t = tl("<act><seq><talk>a b</talk><nop duration='50'/></seq></act><act><talk>c</talk></act>")
    assert spans(t) == [("talk", 0, 200), ("nop", 200, 250), ("talk", 250, 350)]
    assert [mv.act for mv in t.moves] == [0, 0, 1]
    assert t.duration_ms == 350 and t.pending is None


def test_par_children_start_together_and_the_par_lasts_as_its_longest():
    t = tl("<act><par><talk>a b c</talk><expr type='smile' duration='100'/></par><nop duration='1'/></act>")
    assert spans(t) == [("talk", 0, 300), ("expr", 0, 100), ("nop", 300, 301)]


def test_begin_in_seq_is_after_the_previous_end_and_in_par_after_the_start():
    t = tl("<act><seq><nop duration='100'/><nop begin='50' duration='10'/></seq>"
           "<par begin='1000'><nop begin='20' duration='5'/></par></act>")
    assert spans(t) == [("nop", 0, 100), ("nop", 150, 160), ("nop", 1180, 1185)]


def test_end_counts_from_the_origin_duration_from_the_start_and_end_wins():
    t = tl("<act><seq><nop duration='100'/>"
           "<hdmv type='yaw' val='5' begin='100' end='300'/>"          # 200..400: end from origin
           "<hdmv type='yaw' val='5' begin='100' duration='300'/>"     # 500..800
           "<hdmv type='yaw' val='5' duration='999' end='50'/>"        # end wins: 800..850
           "</seq></act>")
    assert spans(t)[1:] == [("hdmv", 200, 400), ("hdmv", 500, 800), ("hdmv", 800, 850)]


def test_smil_clock_values():
    t = tl("<act><seq><nop duration='1.5s'/><nop duration='250ms'/><nop duration='00:01.25'/>"
           "<nop duration='0.01min'/></seq></act>")
    assert [mv.end_ms - mv.start_ms for mv in t.moves] == [1500, 250, 1250, 600]


def test_moves_without_timing_take_the_default_and_nop_takes_nothing():
    t = tl("<act><seq><expr type='fear'/><nop/><fap type='3' val='1'/></seq></act>")
    assert spans(t) == [("expr", 0, DEFAULT_MOVE_MS), ("nop", DEFAULT_MOVE_MS, DEFAULT_MOVE_MS),
                        ("fap", DEFAULT_MOVE_MS, 2 * DEFAULT_MOVE_MS)]


def test_a_moves_own_timing_wins_over_its_container():
    t = tl("<act><par duration='100'><hdmv type='roll' val='3' duration='400'/></par>"
           "<nop duration='1'/></act>")
    assert spans(t) == [("hdmv", 0, 400), ("nop", 100, 101)]   # not cut; next act item at 100


def test_a_talk_with_a_duration_is_stretched_to_it():
    t = tl("<act><talk duration='2s'>one two</talk><talk end='50'>three</talk></act>")
    assert spans(t) == [("talk", 0, 2000), ("talk", 2000, 2050)]


def test_nested_containers():
    t = tl("<act><seq><par><talk>a</talk><seq><nop duration='30'/><nop duration='30'/></seq></par>"
           "<par><seq><par><expr type='smile' duration='10'/></par></seq></par></seq></act>")
    assert spans(t) == [("talk", 0, 100), ("nop", 0, 30), ("nop", 30, 60), ("expr", 100, 110)]
    assert t.moves[3].path == "/fml/story/act/seq/par[2]/seq/par/expr"
    assert t.moves[1].path == "/fml/story/act/seq/par[1]/seq/nop[1]"


def test_repeat_a_number_and_zero():
    t = tl("<act><seq repeat='3'><nop duration='10'/></seq><seq repeat='0'><talk>never</talk></seq>"
           "<nop duration='1'/></act>")
    assert spans(t) == [("nop", 0, 10), ("nop", 10, 20), ("nop", 20, 30), ("nop", 30, 31)]


def test_repeat_with_duration_per_iteration_and_end_bounding_the_whole():
    t = tl("<act><par repeat='3' duration='100'><nop duration='10'/></par>"
           "<par repeat='5' end='250'><nop duration='100'/></par></act>")
    starts = [mv.start_ms for mv in t.moves]
    assert starts == [0, 100, 200, 300, 400, 500]    # the bounded loop starts no 4th pass at 600
    assert t.duration_ms == 600                       # its last move is not cut at 550


def test_repeat_event_uses_its_value_as_a_count():
    model = "<event name='n' val='2'/>"
    assert len(tl("<act><seq repeat='n'><nop duration='5'/></seq></act>", model).moves) == 2
    assert len(tl("<act><seq repeat='n'><nop duration='5'/></seq></act>", model,
                  events={"n": 4}).moves) == 4
    assert tl("<act><seq repeat='n'><nop duration='5'/></seq></act>", model,
              events={"n": 0}).moves == []


def test_indefinite_loop_until_the_event_becomes_non_negative_then_counts_down():
    # thesis 3.4.2: negative loops; set to 2 at 250 ms -> the pass starting at 300 reads 2 and
    # plays that pass and one more.
    model = "<event name='quit' val='-1'/>"
    t = tl("<act><seq repeat='quit'><nop duration='100'/></seq></act>", model,
           events=[("quit", "2", 250)])
    assert [mv.start_ms for mv in t.moves] == [0, 100, 200, 300, 400]
    t = tl("<act><seq repeat='quit'><nop duration='100'/></seq></act>", model,
           events=[("quit", "0", 250)])
    assert [mv.start_ms for mv in t.moves] == [0, 100, 200]
    assert t.pending is None


def test_an_indefinite_loop_never_told_to_stop_is_unrolled_to_a_horizon_then_pending():
    model = "<event name='quit' val='-1'/>"
    t = tl("<act><seq repeat='quit'><nop duration='1000'/></seq></act>", model)
    assert t.pending["event"] == "quit"
    assert LOOP_HORIZON_MS <= t.pending["at_ms"] <= LOOP_HORIZON_MS + 1000
    assert len(t.moves) == pytest.approx(LOOP_HORIZON_MS / 1000, abs=1)


def test_an_empty_indefinite_loop_waits_for_the_event_instead_of_spinning():
    model = "<event name='quit' val='-1'/>"
    t = tl("<act><seq repeat='quit'/><nop duration='1'/></act>", model, events=[("quit", "0", 700)])
    assert spans(t) == [("nop", 700, 701)]


def test_repeat_event_with_a_text_value_is_an_error():
    with pytest.raises(ShowFaceError, match="must be a number"):
        tl("<act><seq repeat='n'><nop/></seq></act>", "<event name='n' val='lots'/>")


EXCL = ("<act><talk>hello there</talk><excl ev_name='user'><talk ev_val='0'>yes</talk>"
        "<talk ev_val='1'>no no</talk></excl><nop duration='1'/></act>")
USER = "<event name='user' val='-1'/>"


def test_excl_waits_and_reports_pending_when_no_value_matches():
    t = tl(EXCL, USER)
    assert t.pending == {"event": "user", "at_ms": 200}
    assert spans(t) == [("talk", 0, 200)]
    assert t.duration_ms == 200
    assert t.to_json()["pending"] == {"event": "user", "at_ms": 200}


def test_excl_with_the_event_set_before_resolution():
    t = tl(EXCL, USER, events={"user": 1})
    assert [(mv.text, mv.start_ms, mv.end_ms) for mv in t.moves] == \
        [("hello there", 0, 200), ("no no", 200, 400), (None, 400, 401)]
    assert t.moves[1].path == "/fml/story/act/excl/talk[2]"
    assert t.pending is None


def test_excl_with_the_event_set_during_the_story_starts_the_branch_then():
    t = tl(EXCL, USER, events=[("user", "5", 100), ("user", "0", 900)])   # 5 matches nothing
    assert [(mv.text, mv.start_ms) for mv in t.moves] == [("hello there", 0), ("yes", 900), (None, 1000)]


def test_excl_takes_the_value_current_when_it_starts_waiting():
    t = tl(EXCL, USER, events=[("user", "0", 50), ("user", "1", 900)])
    assert [mv.text for mv in t.moves[:2]] == ["hello there", "yes"]
    assert t.moves[1].start_ms == 200


def test_excl_duration_counts_from_when_its_choice_starts():
    t = tl("<act><excl ev_name='user' duration='300'><nop ev_val='1' duration='10'/></excl>"
           "<nop duration='1'/></act>", USER, events=[("user", "1", 1000)])
    assert spans(t) == [("nop", 1000, 1010), ("nop", 1300, 1301)]


def test_the_model_initial_value_can_select_a_branch():
    t = tl(EXCL, "<event name='user' val='1'/>")
    assert t.moves[1].text == "no no"


def test_a_later_setting_only_changes_what_comes_after_it():
    # frames stay a pure function of time: the timeline up to the wait is the same either way
    waiting = tl(EXCL, USER)
    answered = tl(EXCL, USER, events=[("user", "1", 5000)])
    assert spans(answered)[:len(waiting.moves)] == spans(waiting)
    assert answered.moves[1].start_ms == 5000


def test_pending_keeps_only_moves_that_start_before_the_wait():
    t = tl("<act><par><excl ev_name='user'><nop ev_val='1'/></excl><seq><nop duration='10'/>"
           "<nop duration='10'/></seq></par></act>", USER)
    assert t.pending == {"event": "user", "at_ms": 0} and t.moves == []
    t = tl("<act><par><seq><nop duration='10'/><excl ev_name='user'><nop ev_val='1'/></excl></seq>"
           "<hdmv type='yaw' val='4' duration='500'/></par></act>", USER)
    assert spans(t) == [("nop", 0, 10), ("hdmv", 0, 500)] and t.pending["at_ms"] == 10


def test_a_value_left_invalid_by_a_direct_change_is_a_clear_error():
    doc = fml.parse("<fml><story><act><expr type='smile'/></act></story></fml>")
    doc.story.children[0].children[0].type = "grin"
    with pytest.raises(ShowFaceError, match="unknown expression type 'grin'"):
        fml.resolve(doc)


def test_unknown_event_names_are_refused():
    with pytest.raises(ShowFaceError, match="declares no event 'nobody'"):
        tl(EXCL, USER, events={"nobody": 1})


def test_behaviour_expands_its_template_with_parameters():
    model = ("<template name='hi'><seq><talk>Hello {who}</talk>"
             "<hdmv type='{axis}' val='{deg}' duration='300'/></seq></template>")
    t = tl("<act><behaviour name='hi' who='Ann' axis='pitch' deg='12'/>"
           "<behaviour name='hi' who='big Bob' axis='yaw' deg='-3'/></act>", model)
    assert [(mv.kind, mv.text, mv.type, mv.val) for mv in t.moves] == [
        ("talk", "Hello Ann", None, None), ("hdmv", None, "pitch", 12),
        ("talk", "Hello big Bob", None, None), ("hdmv", None, "yaw", -3)]
    assert spans(t) == [("talk", 0, 200), ("hdmv", 200, 500), ("talk", 500, 800), ("hdmv", 800, 1100)]
    assert t.moves[2].path == "/fml/story/act/behaviour[2]/seq/talk"


def test_behaviours_nest_and_can_be_excl_choices():
    model = ("<template name='inner'><talk>in {x}</talk></template>"
             "<template name='outer'><behaviour name='inner' x='{y}'/><nop duration='5'/></template>"
             "<event name='e' val='1'/>")
    t = tl("<act><excl ev_name='e'><nop ev_val='0'/><behaviour name='outer' y='deep' ev_val='1'/></excl>"
           "</act>", model)
    assert [(mv.kind, mv.text) for mv in t.moves] == [("talk", "in deep"), ("nop", None)]


def test_figure_3_3_behaviour_says_hello_and_turns(story):
    t = fml.resolve(story("fig3-3-templates.fml"), timing=WordTiming())
    talk, hdmv = t.moves
    assert (talk.text, talk.start_ms, talk.end_ms) == ("Hello", 0, 100)
    # hdmv type 0 = yaw; begin 0 after the talk, end 3 s from the same origin
    assert (hdmv.type, hdmv.val, hdmv.start_ms, hdmv.end_ms) == ("yaw", 30, 100, 3100)


def test_figure_3_6_waits_then_answers(story):
    doc = story("fig3-6-decision.fml")
    assert fml.resolve(doc).pending == {"event": "user", "at_ms": 0}
    assert [mv.text for mv in fml.resolve(doc, events={"user": 0}).moves] == ["Hello"]
    assert [mv.text for mv in fml.resolve(doc, events={"user": 1}).moves] == ["Bye"]


def test_figure_3_7_says_hello_then_smiles_twice(story):
    t = fml.resolve(story("fig3-7-static.fml"), timing=WordTiming())
    assert [(mv.kind, mv.start_ms) for mv in t.moves] == [("talk", 0), ("expr", 100), ("talk", 1600),
                                                         ("expr", 1700)]


def test_figure_3_8_loop_of_questions_and_answers(story):
    doc = story("fig3-8-events.fml")
    t = fml.resolve(doc, timing=WordTiming())
    assert t.pending == {"event": "select", "at_ms": 400}   # waits after the prompt
    log = [("select", "1", 1000), ("select", "-1", 1100), ("select", "0", 3000), ("quit", "0", 3100)]
    t = fml.resolve(doc, events=log, timing=WordTiming())
    texts = [mv.text for mv in t.moves if mv.kind == "talk"]
    assert texts == ["Please choose a question.", "It speaks with a voice made from the person's own "
                     "recordings.", "Please choose a question.",
                     "ShowFace animates a face from a single photograph."]
    assert t.moves[1].start_ms == 1000 and t.moves[3].start_ms == 3000 and t.pending is None


def test_fps_comes_from_the_model_param_or_the_argument():
    assert tl("<act/>").fps == 25
    assert fml.parse("<fml><model><param name='fps' val='30'/></model></fml>").fps == 30
    assert fml.parse("<fml/>").fps is None
    assert tl("<act/>", "<param name='fps' val='30'/>").fps == 30
    assert tl("<act/>", "<param name='fps' val='30'/>", fps=12).fps == 12


def test_default_talk_estimate_grows_with_letters_and_pauses():
    from core.fml.talk_timing import MS_PER_LETTER, EstimatedTalkTiming
    est = EstimatedTalkTiming()
    assert est.duration_ms("abcd", None) == 4 * MS_PER_LETTER
    assert est.duration_ms("ab, cd", None) > est.duration_ms("abcd", None)
    t = tl("<act><talk>Hello</talk></act>", timing=None)
    assert t.moves[0].end_ms == 5 * MS_PER_LETTER


def test_to_json_has_exactly_the_design_keys():
    j = tl(EXCL, USER, events={"user": 0}).to_json()
    assert set(j) == {"fps", "duration_ms", "pending", "moves"}
    assert set(j["moves"][0]) == {"kind", "type", "val", "text", "start_ms", "end_ms", "act", "path"}
    assert j["moves"][0]["path"] == "/fml/story/act/talk"
    assert j["moves"][0]["start_ms"] == 0 and isinstance(j["moves"][0]["start_ms"], int)

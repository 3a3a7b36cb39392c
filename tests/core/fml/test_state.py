"""Timeline.state(t): the face at any instant, ramped smoothly in and out."""
from __future__ import annotations

import numpy as np
import pytest

import core.fml as fml
from core.fml.timeline import RAMP_MS, envelope


def tl(story: str, model: str = "", events=None):
    return fml.resolve(fml.parse(f"<fml><model>{model}</model><story>{story}</story></fml>"),
                       events=events)


def test_expression_ramps_up_holds_and_ramps_down():
    t = tl("<act><expr type='smile' val='80' duration='2000'/></act>")
    values = [t.state(x).expressions.get("smile", 0.0) for x in np.arange(0, 2001, 10)]
    assert values[0] == 0 and values[-1] == 0
    assert max(values) == pytest.approx(0.8)
    assert t.state(1000).expressions == {"smile": pytest.approx(0.8)}
    rise = values[: int(RAMP_MS / 10) + 1]
    assert all(b >= a for a, b in zip(rise, rise[1:]))                  # monotonic attack
    assert t.state(RAMP_MS / 2).expressions["smile"] == pytest.approx(0.4)   # smoothstep midpoint
    steps = np.abs(np.diff(values))
    assert steps.max() < 0.06   # no jump anywhere: 10 ms never moves it more than ~6%


def test_short_moves_ramp_over_a_third_each():
    t = tl("<act><hdmv type='yaw' val='30' duration='300'/></act>")
    assert t.state(100).head["yaw"] == pytest.approx(30)     # full from a third in
    assert t.state(50).head["yaw"] == pytest.approx(15)
    assert t.state(250).head["yaw"] == pytest.approx(15)
    assert envelope(0.0, 0.0, 0.0) == 0


def test_head_angles_of_parallel_moves_add_and_faps_too():
    t = tl("<act><par><hdmv type='yaw' val='10' duration='2000'/><hdmv type='0' val='5' duration='2000'/>"
           "<hdmv type='pitch' val='-4' duration='2000'/><fap type='31' val='100' duration='2000'/>"
           "<fap type='31' val='20' duration='2000'/></par></act>")
    s = t.state(1000)
    assert s.head == {"yaw": pytest.approx(15), "pitch": pytest.approx(-4)}
    assert s.faps == {31: pytest.approx(120)}


def test_strongest_expression_of_a_type_wins_and_normal_fades_others():
    t = tl("<act><par><expr type='anger' val='30' duration='3000'/><expr type='anger' val='60' duration='3000'/>"
           "<expr type='surprise' val='50' duration='3000'/>"
           "<expr type='normal' val='50' begin='1000' duration='2000'/></par></act>")
    assert t.state(700).expressions == {"anger": pytest.approx(0.6), "surprise": pytest.approx(0.5)}
    assert t.state(2000).expressions == {"anger": pytest.approx(0.3), "surprise": pytest.approx(0.25)}


def test_active_talks_and_empty_visemes():
    t = tl("<act><talk>Hello there</talk><talk>again</talk></act>")
    first, second = t.moves
    s = t.state(first.start_ms + 10)
    assert [span.text for span in s.talks] == ["Hello there"] and s.visemes == {}
    assert s.talks[0].path == "/fml/story/act/talk[1]"
    assert [span.text for span in t.state(first.end_ms).talks] == ["again"]   # half-open spans
    assert t.state(second.end_ms + 1).talks == ()


def test_waiting_past_a_pending_excl():
    t = tl("<act><nop duration='500'/><excl ev_name='u'><nop ev_val='1'/></excl></act>",
           "<event name='u' val='0'/>")
    assert not t.state(499).waiting and t.state(500).waiting and t.state(10_000).waiting


def test_state_is_a_pure_function_of_time():
    t = tl("<act><par><expr type='fear' val='40' duration='900'/><hdmv type='roll' val='7' duration='800'/>"
           "</par></act>")
    times = [640.0, 10.0, 333.3, 640.0]
    first = [t.state(x) for x in times]
    assert first[0] == first[3] and first == [t.state(x) for x in times]


def test_frame_times_cover_the_timeline():
    t = tl("<act><nop duration='1000'/></act>")
    assert len(t.frame_times(25)) == 25 and t.frame_times(25)[1] == 40
    assert len(t.frame_times(30)) == 30
    assert len(tl("<act/>").frame_times()) == 1


def test_head_angles_stay_within_the_model_ranges():
    t = tl("<act><par><hdmv type='yaw' val='80' duration='2000'/><hdmv type='pitch' val='-30' duration='2000'/>"
           "<hdmv type='roll' val='25' duration='2000'/></par></act>",
           "<range type='left' val='60'/><range type='up' val='10'/><range type='roll' val='20'/>")
    assert t.state(1000).head == {"yaw": 60, "pitch": -10, "roll": 20}
    t = tl("<act><hdmv type='yaw' val='-80' duration='2000'/></act>", "<range type='left' val='60'/>")
    assert t.state(1000).head == {"yaw": -80}      # only the left turn is limited

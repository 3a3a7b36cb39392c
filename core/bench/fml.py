"""`showface bench fml`: parse + resolve time for a generated story of 10,000 moves.

Baselines in the same run: a plain lxml parse of the same text (what any XML reader must pay)
and an lxml parse with RELAX NG validation (what any schema-checking reader must pay). The face
state is timed per frame over the resolved timeline.
"""
from __future__ import annotations

import time

from lxml import etree

MOVES = 10_000


def generated_story(moves: int = MOVES) -> str:
    """A story of `moves` moves: acts of a par (talk, expr, hdmv) and a seq (fap, nop), with
    templates, a repeat and an excl with its event set, so every construct is exercised."""
    parts = ['<fml><model><param name="fps" val="25"/><event name="pick" val="1"/>',
             '<template name="nod"><seq><hdmv type="pitch" val="{deg}" duration="400"/></seq></template>',
             '</model><story>']
    count, i = 0, 0
    while count < moves:
        parts.append(
            f'<act><par><talk>Sentence number {i} is spoken here.</talk>'
            f'<expr type="smile" val="{i % 100}" duration="1200"/>'
            f'<hdmv type="yaw" val="{i % 30 - 15}" begin="200" end="1.5s"/></par>'
            f'<seq repeat="2"><fap type="{3 + i % 60}" val="{i % 500}" duration="100"/></seq>'
            f'<behaviour name="nod" deg="{5 + i % 5}"/>'
            f'<excl ev_name="pick"><nop ev_val="0" duration="10"/><nop ev_val="1" duration="20"/></excl>'
            f'</act>')
        count += 7   # talk, expr, hdmv, 2 x fap, hdmv from the template, nop
        i += 1
    parts.append('</story></fml>')
    return "".join(parts)


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run(quick: bool = False) -> dict:
    import core.fml as fml
    from core.fml.parser import schema, secure_parser

    text = generated_story()
    data = text.encode("utf-8")
    repeats = 1 if quick else 3
    doc = fml.parse(text)
    timeline = fml.resolve(doc)
    lxml_s = _best(lambda: etree.fromstring(data, secure_parser()), repeats)
    validate_s = _best(lambda: schema().validate(etree.fromstring(data, secure_parser()).getroottree()),
                       repeats)
    parse_s = _best(lambda: fml.parse(text), repeats)
    resolve_s = _best(lambda: fml.resolve(doc), repeats)
    dumps_s = _best(lambda: fml.dumps(doc), repeats)
    frames = timeline.frame_times()[:: 10 if quick else 1][:2000]
    state_s = _best(lambda: [timeline.state(float(t)) for t in frames], 1)
    return {
        "moves_resolved": len(timeline.moves),
        "story_bytes": len(data),
        "story_duration_s": timeline.duration_ms / 1000.0,
        "baseline_lxml_parse_ms": 1000 * lxml_s,
        "baseline_lxml_parse_and_relaxng_ms": 1000 * validate_s,
        "fml_parse_ms": 1000 * parse_s,
        "fml_resolve_ms": 1000 * resolve_s,
        "fml_parse_plus_resolve_ms": 1000 * (parse_s + resolve_s),
        "parse_plus_resolve_over_lxml_parse": (parse_s + resolve_s) / lxml_s,
        "parse_over_lxml_parse_and_relaxng": parse_s / validate_s,
        "fml_write_ms": 1000 * dumps_s,
        "state_per_frame_us": 1e6 * state_s / max(len(frames), 1),
        "state_frames_per_s": len(frames) / state_s if state_s > 0 else float("inf"),
    }

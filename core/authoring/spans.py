"""Exact time spans of containers, behaviours and acts, recorded while resolving.

The Timeline has only moves; a container's span (its `duration` may outlast its content, its
`begin` delays it) is known to the resolver alone. This subclass of the core resolver records
(path, node, start, end) at every container it places, so the timeline editor draws groups and
acts where they really are. Moves are taken from core.fml.resolve itself.
"""
from __future__ import annotations

from dataclasses import dataclass

from core.fml import model as m
from core.fml.events import EventLog
from core.fml.resolver import INF, _Resolver, child_paths
from core.fml.talk_timing import EstimatedTalkTiming


@dataclass(frozen=True)
class Span:
    path: str
    node: object
    start_ms: float
    end_ms: float          # math.inf when it waits on an event
    act: int


class _SpanResolver(_Resolver):
    def __init__(self, *args):
        super().__init__(*args)
        self.spans: list[Span] = []

    def story(self) -> float:
        t = 0.0
        for self.act, (act, path) in enumerate(child_paths(self.doc.story.children, "/fml/story")):
            start = t
            t = self.sequence(act.children, t, path)
            self.spans.append(Span(path, act, start, t, self.act))
        return t

    def place(self, node: m.Node, origin: float, path: str) -> float:
        end = super().place(node, origin, path)
        if not isinstance(node, m.Move) and origin != INF:
            begin = 0.0 if isinstance(node, m.Behaviour) else (self.clock(node, "begin") or 0.0)
            self.spans.append(Span(path, node, origin + begin, end, self.act))
        return end


def container_spans(doc: m.Document, events=None, timing=None) -> list[Span]:
    """Every act, container and behaviour placed in the story (a repeated container once, spanning all its rounds)."""
    declared = {e.name: e.val for e in doc.model.of(m.Event)}
    resolver = _SpanResolver(doc, EventLog.build(declared, events), timing or EstimatedTalkTiming())
    resolver.story()
    return resolver.spans

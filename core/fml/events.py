"""External events as a log (thesis §3.5): (name, value, set_at_ms) entries.

Keeping every setting with its time keeps frames a pure function of time: resolving the same
document with the same log always gives the same timeline, and a log that grows (the user
answers at 4.2 s) only changes what comes after the answer. The model's `<event val>` is the
value before anything is set; `--event n=v` on the command line sets it at time 0.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Iterable, Mapping

from core.errors import ShowFaceError
from core.fml.values import event_value

INITIAL_MS = float("-inf")


@dataclass(frozen=True)
class EventSetting:
    name: str
    value: str
    set_at_ms: float


@dataclass
class EventLog:
    entries: list[EventSetting] = field(default_factory=list)

    @classmethod
    def build(cls, declared: Mapping[str, str | None], events=None) -> "EventLog":
        """From the model's declarations and `events`: a mapping name -> value (set at 0), an
        iterable of (name, value, set_at_ms) or EventSetting, or an EventLog."""
        log = cls([EventSetting(n, v, INITIAL_MS) for n, v in declared.items() if v is not None])
        if isinstance(events, EventLog):
            more: Iterable = events.entries
        elif isinstance(events, Mapping):
            more = [EventSetting(str(n), str(v), 0.0) for n, v in events.items()]
        else:
            more = [e if isinstance(e, EventSetting) else EventSetting(str(e[0]), str(e[1]), float(e[2]))
                    for e in (events or ())]
        for entry in more:
            if entry.name not in declared:
                known = ", ".join(sorted(declared)) or "none"
                raise ShowFaceError(f"the story declares no event {entry.name!r} (events: {known})",
                                    hint=f'add <event name="{entry.name}" val="-1"/> to the model')
            log.entries.append(entry)
        log.entries.sort(key=lambda e: e.set_at_ms)     # stable: later settings win ties
        return log

    def settings(self, name: str) -> list[EventSetting]:
        return [e for e in self.entries if e.name == name]

    def value_at(self, name: str, t_ms: float) -> float | str | None:
        """The value current at t (the last setting at or before t)."""
        current = None
        for e in self.entries:
            if e.set_at_ms > t_ms:
                break
            if e.name == name:
                current = e.value
        return event_value(current)

    def changes_after(self, name: str, t_ms: float) -> list[EventSetting]:
        entries = self.settings(name)
        times = [e.set_at_ms for e in entries]
        return entries[bisect.bisect_right(times, t_ms):]

    def set(self, name: str, value, at_ms: float) -> None:
        """Append a setting (the player does this when the user answers)."""
        self.entries.append(EventSetting(name, str(value), float(at_ms)))
        self.entries.sort(key=lambda e: e.set_at_ms)

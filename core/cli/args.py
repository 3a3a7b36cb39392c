"""Argument parsing shared by several `showface` commands."""
from __future__ import annotations

import math

from core.errors import ShowFaceError


def parse_events(items: list[str]) -> list[tuple[str, str, float]]:
    """`name=value` (set at 0) or `name=value@ms` (set at that time in the story)."""
    out = []
    for item in items or []:
        name, sep, rest = item.partition("=")
        value, _, at = rest.partition("@")
        if not sep or not name.strip() or not value.strip():
            raise ShowFaceError(f"bad --event {item!r}", hint="use --event name=value or name=value@ms")
        try:
            at_ms = float(at) if at else 0.0
            if not 0.0 <= at_ms < math.inf:
                raise ValueError(at)
        except ValueError:
            raise ShowFaceError(f"bad time in --event {item!r}",
                                hint="use name=value@1500 (milliseconds from the story's start)") from None
        out.append((name.strip(), value.strip(), at_ms))
    return out
